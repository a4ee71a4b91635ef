#include "sim/terrain/flat_terrain.h"

#include <cmath>

#include "core/error.h"

namespace sirvio::sim {

FlatTerrain::FlatTerrain(double height, double size)
    : height_(height),
      bounds_(Eigen::Vector2d(-0.5 * size, -0.5 * size), Eigen::Vector2d(0.5 * size, 0.5 * size)) {
  if (!std::isfinite(height)) throw Error("flat terrain: height must be finite");
  if (!(size > 0.0) || !std::isfinite(size)) throw Error("flat terrain: size must be positive");
}

std::optional<TerrainHit> FlatTerrain::intersect(const Eigen::Vector3d& origin,
                                                 const Eigen::Vector3d& direction,
                                                 double max_distance) const {
  if (!(direction.z() < 0.0) || !(origin.z() > height_)) return std::nullopt;
  const double s = (height_ - origin.z()) / direction.z();
  if (!(s > 0.0) || s > max_distance) return std::nullopt;
  TerrainHit hit;
  hit.point = origin + s * direction;
  hit.point.z() = height_;
  if (!bounds_.contains(hit.point.head<2>())) return std::nullopt;
  hit.distance = s;
  return hit;
}

}  // namespace sirvio::sim

#include "sim/terrain/tilted_plane_terrain.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace sirvio::sim {

TiltedPlaneTerrain::TiltedPlaneTerrain(const Eigen::Vector3d& point, double slope_rad,
                                       double azimuth_rad, double size)
    : point_(point),
      bounds_(Eigen::Vector2d(-0.5 * size, -0.5 * size), Eigen::Vector2d(0.5 * size, 0.5 * size)) {
  if (!point.allFinite() || !std::isfinite(azimuth_rad))
    throw Error("tilted terrain: point and azimuth must be finite");
  if (!(slope_rad >= 0.0 && slope_rad < 0.5 * M_PI))
    throw Error("tilted terrain: slope must lie in [0, 90) degrees");
  if (!(size > 0.0) || !std::isfinite(size)) throw Error("tilted terrain: size must be positive");
  gradient_ = std::tan(slope_rad) * Eigen::Vector2d(std::cos(azimuth_rad), std::sin(azimuth_rad));
  normal_ = Eigen::Vector3d(-gradient_.x(), -gradient_.y(), 1.0).normalized();
  min_height_ = std::numeric_limits<double>::max();
  max_height_ = std::numeric_limits<double>::lowest();
  for (auto corner : {Eigen::AlignedBox2d::BottomLeft, Eigen::AlignedBox2d::BottomRight,
                      Eigen::AlignedBox2d::TopLeft, Eigen::AlignedBox2d::TopRight}) {
    const Eigen::Vector2d c = bounds_.corner(corner);
    min_height_ = std::min(min_height_, height(c.x(), c.y()));
    max_height_ = std::max(max_height_, height(c.x(), c.y()));
  }
}

double TiltedPlaneTerrain::height(double x, double y) const {
  const Eigen::Vector2d q(std::clamp(x, bounds_.min().x(), bounds_.max().x()),
                          std::clamp(y, bounds_.min().y(), bounds_.max().y()));
  return point_.z() + gradient_.dot(q - point_.head<2>());
}

std::optional<TerrainHit> TiltedPlaneTerrain::intersect(const Eigen::Vector3d& origin,
                                                        const Eigen::Vector3d& direction,
                                                        double max_distance) const {
  const double approach = normal_.dot(direction);
  const double above = normal_.dot(origin - point_);
  if (!(approach < 0.0) || !(above > 0.0)) return std::nullopt;
  const double s = -above / approach;
  if (!(s > 0.0) || s > max_distance) return std::nullopt;
  TerrainHit hit;
  hit.point = origin + s * direction;
  if (!bounds_.contains(hit.point.head<2>())) return std::nullopt;
  hit.normal = normal_;
  hit.distance = s;
  return hit;
}

void TiltedPlaneTerrain::heightRange(const Eigen::AlignedBox2d& box, double* lo,
                                     double* hi) const {
  // A plane takes its extremes at the corners of the (clamped) box.
  const Eigen::AlignedBox2d b = box.intersection(bounds_);
  *lo = std::numeric_limits<double>::max();
  *hi = std::numeric_limits<double>::lowest();
  for (auto corner : {Eigen::AlignedBox2d::BottomLeft, Eigen::AlignedBox2d::BottomRight,
                      Eigen::AlignedBox2d::TopLeft, Eigen::AlignedBox2d::TopRight}) {
    const Eigen::Vector2d c = b.isEmpty() ? box.corner(corner) : b.corner(corner);
    *lo = std::min(*lo, height(c.x(), c.y()));
    *hi = std::max(*hi, height(c.x(), c.y()));
  }
}

}  // namespace sirvio::sim

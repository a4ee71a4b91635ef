#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

// A terrain surface z = h(x, y) in the world frame W (z up, metres).
namespace sirvio::sim {

struct TerrainHit {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   // in W
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); // unit, pointing up out of the ground
  double distance = 0.0;                             // along the ray, metres
};

class Terrain {
 public:
  virtual ~Terrain() = default;

  // Height at (x, y); outside bounds() the value is the nearest edge's (clamped).
  virtual double height(double x, double y) const = 0;
  // Unit surface normal at (x, y), z component > 0.
  virtual Eigen::Vector3d normal(double x, double y) const = 0;
  // First intersection of origin + s·direction for s in (0, max_distance]; direction is a
  // unit vector. First hit, so canyon walls occlude what lies behind them.
  virtual std::optional<TerrainHit> intersect(const Eigen::Vector3d& origin,
                                              const Eigen::Vector3d& direction,
                                              double max_distance) const = 0;
  // Like intersect(), for a consumer that resolves only detail larger than
  // footprint_per_metre · s at distance s (a renderer's pixel): the terrain may leave out
  // relief finer than that, which moves the hit by less than a footprint.
  virtual std::optional<TerrainHit> intersectAtScale(const Eigen::Vector3d& origin,
                                                     const Eigen::Vector3d& direction,
                                                     double max_distance,
                                                     double footprint_per_metre) const {
    return intersect(origin, direction, max_distance);
  }
  // Normal smoothed to a footprint of `footprint` metres (relief finer than that is left
  // out), so that shading does not alias.
  virtual Eigen::Vector3d normalAtScale(double x, double y, double footprint) const {
    return normal(x, y);
  }
  // The (x, y) rectangle where the terrain is defined.
  virtual Eigen::AlignedBox2d bounds() const = 0;
  // Lowest and highest height over bounds(), for ray bounds and trajectory checks.
  virtual double minHeight() const = 0;
  virtual double maxHeight() const = 0;
};

}  // namespace sirvio::sim

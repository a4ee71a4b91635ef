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

// What a renderer's mesh vertex needs of the surface at one (x, y).
struct SurfaceSample {
  double height = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, z > 0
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
  // Height and normal as intersectAtScale() resolves them for a pixel whose footprint on the
  // ground is `footprint` metres: the surface a renderer's mesh samples, so that its image
  // agrees with pixel rays cast through intersectAtScale().
  virtual SurfaceSample surfaceAtScale(double x, double y, double footprint) const {
    return {height(x, y), normalAtScale(x, y, footprint)};
  }
  // surfaceAtScale() at n points (a renderer's mesh patch): out[i] for (x[i], y[i]).
  virtual void surfacesAtScale(const double* x, const double* y, const double* footprint,
                               SurfaceSample* out, int n) const {
    for (int i = 0; i < n; ++i) out[i] = surfaceAtScale(x[i], y[i], footprint[i]);
  }
  // Height without the relief finer than the terrain's own grid (cheap): for level-of-detail
  // decisions, which need the distance to the ground but not its detail.
  virtual double coarseHeight(double x, double y) const { return height(x, y); }
  // Lower and upper bounds of the height over `box` (conservative), for view culling.
  virtual void heightRange(const Eigen::AlignedBox2d& box, double* lo, double* hi) const {
    *lo = minHeight();
    *hi = maxHeight();
  }
  // The (x, y) rectangle where the terrain is defined.
  virtual Eigen::AlignedBox2d bounds() const = 0;
  // Lowest and highest height over bounds(), for ray bounds and trajectory checks.
  virtual double minHeight() const = 0;
  virtual double maxHeight() const = 0;
};

}  // namespace sirvio::sim

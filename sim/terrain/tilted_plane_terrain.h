#pragma once

#include "sim/terrain/terrain.h"

namespace sirvio::sim {

// The plane through `point` rising at `slope_rad` towards azimuth `azimuth_rad` (from +x
// towards +y), over a square of side `size` centred on the origin: analytic checks of
// intersection and of everything that depends on a non-level surface.
class TiltedPlaneTerrain : public Terrain {
 public:
  TiltedPlaneTerrain(const Eigen::Vector3d& point, double slope_rad, double azimuth_rad,
                     double size);

  double height(double x, double y) const override;
  Eigen::Vector3d normal(double, double) const override { return normal_; }
  std::optional<TerrainHit> intersect(const Eigen::Vector3d& origin,
                                      const Eigen::Vector3d& direction,
                                      double max_distance) const override;
  void heightRange(const Eigen::AlignedBox2d& box, double* lo, double* hi) const override;
  Eigen::AlignedBox2d bounds() const override { return bounds_; }
  double minHeight() const override { return min_height_; }
  double maxHeight() const override { return max_height_; }

 private:
  Eigen::Vector3d point_;
  Eigen::Vector2d gradient_;
  Eigen::Vector3d normal_;
  Eigen::AlignedBox2d bounds_;
  double min_height_, max_height_;
};

}  // namespace sirvio::sim

#pragma once

#include "sim/terrain/terrain.h"

namespace sirvio::sim {

// z = height over a square of side `size` centred on the origin; analytic everywhere
// (the paper's scale-observability test flies over it).
class FlatTerrain : public Terrain {
 public:
  FlatTerrain(double height, double size);

  double height(double, double) const override { return height_; }
  Eigen::Vector3d normal(double, double) const override { return Eigen::Vector3d::UnitZ(); }
  std::optional<TerrainHit> intersect(const Eigen::Vector3d& origin,
                                      const Eigen::Vector3d& direction,
                                      double max_distance) const override;
  Eigen::AlignedBox2d bounds() const override { return bounds_; }
  double minHeight() const override { return height_; }
  double maxHeight() const override { return height_; }

 private:
  double height_;
  Eigen::AlignedBox2d bounds_;
};

}  // namespace sirvio::sim

#pragma once

#include <Eigen/Geometry>
#include <memory>

#include "sim/terrain/terrain.h"
#include "sim/terrain/terrain_factory.h"

// Views and terrains the sim tests share.
namespace sirvio::sim::testing {

// Nadir camera at p: C's x along W's x, y along −y, optical axis straight down.
inline Eigen::Isometry3d nadir(const Eigen::Vector3d& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  T.translation() = p;
  return T;
}

// The default canyon (81.92 km square, 40 m posts), built once per test binary.
inline std::shared_ptr<const Terrain> defaultCanyon() {
  static const auto terrain = makeTerrain(TerrainOptions{});
  return terrain;
}

}  // namespace sirvio::sim::testing

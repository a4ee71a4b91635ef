#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>

#include "core/sensor_options.h"
#include "core/types.h"
#include "sim/sensors/simulation_seeds.h"
#include "sim/terrain/terrain.h"

// The laser range finder (DLEM-30 by default): the true range is where the beam, the LRF
// frame's z axis through T_IC·T_CL, first meets the terrain; the reading adds N(0, σ²).
// Outside [min_range, max_range] there is no reading, never a made-up one.
namespace sirvio::sim {

class LrfModel {
 public:
  LrfModel(const LrfOptions& options, const Eigen::Isometry3d& T_IC,
           std::shared_ptr<const Terrain> terrain, uint64_t seed, bool noise = true);

  // Where the beam meets the terrain from IMU pose T_WI, if it does within max_range
  // (also when nearer than min_range: the point exists, the LRF just cannot read it).
  std::optional<TerrainHit> beamHit(const Eigen::Isometry3d& T_WI) const;
  // The true range when it is within [min_range, max_range].
  std::optional<double> trueRange(const Eigen::Isometry3d& T_WI) const;
  // A noisy reading at time t, or nothing out of range.
  std::optional<RangeSample> measure(double t, const Eigen::Isometry3d& T_WI);

  // Beam origin and direction in W.
  Eigen::Isometry3d T_WL(const Eigen::Isometry3d& T_WI) const { return T_WI * T_IL_; }

 private:
  LrfOptions options_;
  Eigen::Isometry3d T_IL_;
  std::shared_ptr<const Terrain> terrain_;
  GaussianSource noise_source_;
  bool noise_;
};

}  // namespace sirvio::sim

#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include "core/ground_truth.h"
#include "core/lrf_beam.h"
#include "core/sensor_options.h"
#include "core/types.h"
#include "sim/terrain/terrain.h"

// The true planarity error of a range facet (the paper's Fig. 8a) for a simulated dataset:
// each track's true terrain point is the terrain hit of its first observation's ray from the
// true camera pose; the true range is the terrain hit of the LRF beam at the frame's time;
// the error is factors' facetPlanarityError of the three tracks' points. The EKF reports it
// per frame (EkfEstimator::setFacetPlanarityHook) as its facet_planarity_error diagnostic.
namespace sirvio {

class FacetPlanarityTruth {
 public:
  FacetPlanarityTruth(std::shared_ptr<const sim::Terrain> terrain, const GroundTruth& truth,
                      const SensorOptions& sensors);

  // Records the terrain point of every track first seen in this frame.
  void observe(const FrameTracks& frame);
  // NaN-free: empty when a track has no point, the truth does not cover t, or the beam
  // misses the terrain.
  std::optional<double> planarityError(double t, const std::array<uint64_t, 3>& track_ids) const;
  // The true terrain point of a track, once observe() has seen its first observation.
  std::optional<Eigen::Vector3d> point(uint64_t track_id) const;

 private:
  std::optional<Eigen::Vector3d> hit(const Eigen::Isometry3d& T_WC, const Eigen::Vector3d& o_C,
                                     const Eigen::Vector3d& d_C) const;

  std::shared_ptr<const sim::Terrain> terrain_;
  const GroundTruth& truth_;
  Eigen::Isometry3d T_IC_;
  LrfBeam beam_;
  std::map<uint64_t, Eigen::Vector3d> points_W_;
};

}  // namespace sirvio

#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include "backend_ekf/ekf_options.h"
#include "core/estimator.h"
#include "core/sensor_options.h"

// The reference xVIO-style EKF (issue 9, docs/ekf.md): IMU state, a window of IMU pose clones
// and anchored inverse-depth SLAM features; SLAM updates, and per ekf.lrf_mode no LRF use,
// xVIO's range-facet update, or the paper's range features. Follows the Estimator contract
// of core/estimator.h. Orchestration only: the pieces live in ekf_state, imu_propagator,
// feature_init, slam_update, range_update and clone_window.
namespace sirvio {

class EkfEstimator final : public Estimator {
 public:
  EkfEstimator(const EkfOptions& options, const SensorOptions& sensors);
  ~EkfEstimator() override;

  void initialize(const InitialState& prior) override;
  InputStatus addImu(const ImuSample& sample) override;
  InputStatus addFrame(const FrameTracks& tracks) override;
  StateEstimate estimate() const override;
  EstimatorStatus status() const override;
  FrameDiagnostics lastFrameDiagnostics() const override;

  // Optional ground truth for the facet's planarity error (paper Fig. 8a): given the frame
  // time and the facet's three track ids, the true planarity error (facetPlanarityError of
  // factors/), or nullopt. Without a hook the diagnostic is NaN.
  using PlanarityHook =
      std::function<std::optional<double>(double t, const std::array<uint64_t, 3>& track_ids)>;
  void setFacetPlanarityHook(PlanarityHook hook);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sirvio

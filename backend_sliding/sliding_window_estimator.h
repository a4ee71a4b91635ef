#pragma once

#include <memory>
#include <vector>

#include "backend_sliding/sliding_options.h"
#include "core/estimator.h"
#include "core/sensor_options.h"

// The sliding-window smoother (issue 10, docs/sliding_window.md): a fixed-lag Ceres
// smoother over K keyframes with IMU preintegration, anchored inverse-depth features, the LRF
// as range features (range-anchored inverse depth) or range facets, and marginalization of
// the oldest keyframe into a Schur-complement prior. It implements the Estimator contract of
// core/estimator.h: the same inputs as the EKF, the same estimate and covariance order.
namespace sirvio {

class SlidingWindowEstimator final : public Estimator {
 public:
  // Throws Error for options that do not fit together.
  SlidingWindowEstimator(const SlidingOptions& options, const SensorOptions& sensors);
  ~SlidingWindowEstimator() override;

  void initialize(const InitialState& prior) override;
  InputStatus addImu(const ImuSample& sample) override;
  InputStatus addFrame(const FrameTracks& tracks) override;
  StateEstimate estimate() const override;
  EstimatorStatus status() const override;
  FrameDiagnostics lastFrameDiagnostics() const override;

  // The states of the window, oldest first (tests and eval: lag, batch comparisons).
  std::vector<NavState> windowStates() const;

 private:
  friend struct SlidingWindowAccess;  // backend_sliding/estimator_access.h
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sirvio

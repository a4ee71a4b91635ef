#pragma once

#include "core/types.h"

namespace sirvio {

// What every back-end implements (backend_ekf::EkfEstimator,
// backend_sliding::SlidingWindowEstimator). Both consume the same IMU samples and
// FrameTracks, so any difference in their results comes from the estimator alone.
class Estimator {
 public:
  virtual void initialize(const InitialState& prior) = 0;
  virtual void addImu(const ImuSample& sample) = 0;
  virtual void addFrame(const FrameTracks& tracks) = 0;
  virtual StateEstimate estimate() const = 0;
  virtual ~Estimator() = default;
};

}  // namespace sirvio

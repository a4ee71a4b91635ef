#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "core/types.h"

// Ground truth between its samples: a dataset's state_groundtruth_estimate0 (or the states a
// simulator streamed) as a function of time. Between two samples the position, velocity and
// biases are interpolated linearly and the attitude by slerp, with the fraction taken from the
// whole-nanosecond stamps (core/time.h), so that a query at a sample's own time returns that
// sample exactly.
namespace sirvio {

class GroundTruth {
 public:
  // States in strictly increasing time; `source` names them in errors (file or "sim").
  GroundTruth(std::vector<NavState> states, std::string source);

  bool empty() const { return states_.empty(); }
  size_t size() const { return states_.size(); }
  double startTime() const;
  double endTime() const;
  const std::vector<NavState>& states() const { return states_; }

  // True when t lies within [first sample, last sample].
  bool covers(double t) const;
  // The state at t; Error when t lies outside the samples.
  NavState at(double t) const;
  // T_WI at t.
  Eigen::Isometry3d pose(double t) const;

 private:
  std::vector<NavState> states_;
  std::vector<int64_t> ns_;
  std::string source_;
};

}  // namespace sirvio

#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/types.h"

// What every back-end implements (backend_ekf::EkfEstimator,
// backend_sliding::SlidingWindowEstimator). Both consume the same IMU samples and
// FrameTracks, so any difference in their results comes from the estimator alone.
//
// The contract, the same for both:
// - initialize(prior) once, before any input; prior.state.t is the time the estimator starts
//   at (the first IMU sample's). It throws Error for an invalid prior
//   (InitialState::validate).
// - Inputs come in time order: every IMU sample with t ≤ frame.t is given before
//   addFrame(frame). A back-end may hold the last IMU reading constant up to frame.t.
// - An input a back-end cannot use (non-finite, out of order, before initialize, a gap it
//   cannot bridge, a frame with nothing usable) is refused: the call returns an InputStatus
//   with the reason, logs LOG(WARNING), and leaves the estimate as it was. Nothing throws on
//   measurement data. The checks both back-ends share are core/input_checks.h; an IMU gap
//   beyond what a back-end bridges and a clock that goes back stop it (kDiverged).
// - estimate() is the state at the time of the last frame accepted (after its update), or
//   the prior before the first frame; its covariance is that of [δp δv δθ δb_g δb_a].
// - status() says whether the estimate can be trusted. Once diverged (NaN, a covariance or
//   information matrix that is not positive definite, a failed solve, ...) a back-end stays
//   diverged, refuses further input and keeps the reason and the time it happened.
namespace sirvio {

struct InputStatus {
  bool accepted = true;
  std::string reason;  // why the input was refused; empty when accepted

  static InputStatus ok() { return {}; }
  static InputStatus refused(std::string why) { return {false, std::move(why)}; }
};

struct EstimatorStatus {
  enum class Code { kUninitialized, kRunning, kDiverged };
  Code code = Code::kUninitialized;
  std::string reason;  // for kDiverged: what was detected
  double t = 0.0;      // for kDiverged: the time of the input that revealed it

  bool diverged() const { return code == Code::kDiverged; }
};

// Per-frame figures a back-end reports for evaluation (updates accepted and gated per type,
// features, ms per frame, ...): name and value, the same names in the same order for every
// frame of one back-end and mode, so that eval can write them as CSV columns.
using FrameDiagnostics = std::vector<std::pair<std::string, double>>;

class Estimator {
 public:
  virtual void initialize(const InitialState& prior) = 0;
  virtual InputStatus addImu(const ImuSample& sample) = 0;
  virtual InputStatus addFrame(const FrameTracks& tracks) = 0;
  virtual StateEstimate estimate() const = 0;
  virtual EstimatorStatus status() const = 0;
  // The diagnostics of the last frame given to addFrame (accepted or not).
  virtual FrameDiagnostics lastFrameDiagnostics() const = 0;
  virtual ~Estimator() = default;
};

}  // namespace sirvio

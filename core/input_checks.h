#pragma once

#include <string>

#include "core/sensor_options.h"
#include "core/types.h"

// The input checks both back-ends apply in addImu/addFrame (core/estimator.h's contract,
// docs/reliability.md's hostile-stream table), in one place so that they refuse alike.
namespace sirvio {

// Why an LRF reading cannot come from the sensor, or "" when it can: it must be finite,
// positive and at most max_range + 5σ (the simulated and the real LRF report readings whose
// true range lies in [min_range, max_range], plus noise of σ).
std::string lrfReadingProblem(double range, const LrfOptions& lrf);

// Why a frame's tracks cannot be used, or "" when they can: every observation finite with
// track_length >= 1, a range feature's range a valid LRF reading, the frame's own LRF reading
// valid when there is one.
std::string frameTracksProblem(const FrameTracks& tracks, const LrfOptions& lrf);

// An IMU stamp this far (s) before the last one accepted is no reordered sample but a clock
// that went back: ten sample periods. A back-end stops (kDiverged) rather than integrate a
// stream whose times no longer tell how long the vehicle moved.
double clockJumpThreshold(const ImuOptions& imu);

}  // namespace sirvio

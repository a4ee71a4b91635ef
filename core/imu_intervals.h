#pragma once

#include <algorithm>
#include <cstddef>

// The IMU held piecewise constant [F eq. 30]: sample k's rates hold from its time to the next
// sample's (the last one's to the end of the window). The one clipping of samples to a window
// [t0, t1], used by ImuPreintegration::integrate and by the front-end's gyro rotation
// (FrameInputs), so the two cannot disagree on which part of a sample counts.
namespace sirvio {

// Calls f(sample, dt) for every sample of the time-ordered `samples` (ImuSample or alike, with
// a member t in seconds) that covers part of [t0, t1], with dt > 0 the length it covers.
// Nothing is called for the part of [t0, t1] before the first sample.
template <class Samples, class F>
void forEachImuInterval(const Samples& samples, double t0, double t1, F&& f) {
  for (std::size_t k = 0; k < samples.size() && samples[k].t < t1; ++k) {
    const double start = std::max(samples[k].t, t0);
    const double end = k + 1 < samples.size() ? std::min(samples[k + 1].t, t1) : t1;
    if (end > start) f(samples[k], end - start);
  }
}

}  // namespace sirvio

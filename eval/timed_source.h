#pragma once

#include <chrono>

#include "core/cpu_clock.h"
#include "core/measurement_source.h"

// A MeasurementSource that measures the time spent producing its events (for a simulator:
// rendering or feature simulation, IMU and LRF models), wall and CPU of the calling thread,
// so that a Monte Carlo can split a run's time into sensor simulation, front-end and each
// estimator.
namespace sirvio {

class TimedSource : public MeasurementSource {
 public:
  explicit TimedSource(MeasurementSource& source) : source_(source) {}

  bool next(MeasurementEvent* event) override {
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = threadCpuSeconds();
    const bool more = source_.next(event);
    cpu_seconds_ += threadCpuSeconds() - cpu0;
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return more;
  }
  bool yieldsTracks() const override { return source_.yieldsTracks(); }
  size_t frameCount() const override { return source_.frameCount(); }

  double seconds() const { return seconds_; }
  double cpuSeconds() const { return cpu_seconds_; }

 private:
  MeasurementSource& source_;
  double seconds_ = 0.0;
  double cpu_seconds_ = 0.0;
};

}  // namespace sirvio

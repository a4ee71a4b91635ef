#pragma once

#include "core/measurement_source.h"
#include "sim/simulation.h"

// The in-memory SimulationStream as a core MeasurementSource, so that a program runs the same
// loop (frontend/frame_stream.h) over the simulator as over the dataset written from it. IMU
// events carry the simulator's ground truth (biases included).
namespace sirvio::sim {

class SimulationSource : public MeasurementSource {
 public:
  // The stream must outlive the source.
  explicit SimulationSource(SimulationStream& stream) : stream_(stream) {}

  bool next(MeasurementEvent* event) override;
  bool yieldsTracks() const override { return stream_.featureMode(); }
  size_t frameCount() const override { return stream_.frameCount(); }

 private:
  SimulationStream& stream_;
};

}  // namespace sirvio::sim

#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "core/sensor_options.h"
#include "sim/simulation.h"

// Writes a simulation to disk as a EuRoC-layout dataset (docs/architecture.md, "Dataset layout")
// with core's DatasetWriter: imu0, lrf0, ground truth at IMU rate, and cam0 images (images
// mode) or mav0/tracks0/data.csv written by FrameTracksWriter (features mode). Beside mav0/
// it writes sim.yaml: the sensors and sim sections and the seed that reproduce the run.
namespace sirvio::sim {

struct GenerateProgress {
  double fraction = 0.0;       // of the stream's events
  size_t frames = 0;           // images or track frames written so far
  size_t total_frames = 0;
  double frames_per_second = 0.0;  // wall clock
};

struct GenerateSummary {
  size_t imu = 0, ranges = 0, frames = 0, observations = 0, range_features = 0;
  double sim_seconds = 0.0;   // simulated time
  double wall_seconds = 0.0;  // time it took
};

// The relative path of the feature-mode tracks inside a dataset.
inline const char* kTracksPath = "mav0/tracks0/data.csv";

// Runs `stream` to its end into `out_dir`. Refuses an existing out_dir unless `overwrite`.
// `progress`, when set, is called after every frame.
GenerateSummary generateDataset(SimulationStream& stream, uint64_t seed,
                                const std::string& out_dir, bool overwrite,
                                const std::function<void(const GenerateProgress&)>& progress = {});

// The sim.yaml text: a config file (sensors and sim sections) that reproduces the run with
// the seed given in its comment.
std::string simulationConfigText(const SimulationStream& stream, uint64_t seed);

}  // namespace sirvio::sim

// sirvio_sim: writes a simulated MAHD descent (or the scale test) as a EuRoC-layout dataset
// with ground truth, rendered images (--mode images) or feature-level tracks
// (--mode features). Thin: parses flags and calls sim::generateDataset.
#include <gflags/gflags.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "apps/app_support.h"
#include "core/config.h"
#include "core/error.h"
#include "core/sensor_options.h"
#include "sim/dataset_generator.h"
#include "sim/simulation.h"

DEFINE_string(config, "config/mahd.yaml", "config file with sensors and sim sections");
DEFINE_uint64(seed, 1, "run seed: every noise source and the trajectory sampler derive from it");
DEFINE_string(out, "", "output dataset folder (refused if it exists, unless --overwrite)");
DEFINE_string(mode, "", "images | features (default: sim.mode of the config)");
DEFINE_bool(overwrite, false, "replace an existing output folder's dataset");
DEFINE_int32(threads, 0, "render threads (default: sim.render.threads of the config)");
DEFINE_double(duration, 0.0, "seconds to simulate (default: sim.duration, 0 = the whole trajectory)");
DEFINE_bool(print_config, false, "print the effective sensors and sim sections and exit");

namespace {

bool progress_shown = false;  // a progress line is open on stderr
std::vector<std::string> config_sets;

int run() {
  using namespace sirvio;
  if (FLAGS_out.empty() && !FLAGS_print_config) throw Error("--out is required");
  if (!FLAGS_out.empty() && std::filesystem::exists(FLAGS_out) && !FLAGS_overwrite)
    throw Error(FLAGS_out, 0, "output folder exists; pass --overwrite to replace it");

  const ConfigFile config = apps::loadConfig(FLAGS_config, config_sets);
  SensorOptions sensors;
  config.read("sensors", sensors);
  sensors.validate(config.file());
  sim::SimOptions options;
  config.read("sim", options);
  if (!FLAGS_mode.empty()) {
    if (FLAGS_mode != "images" && FLAGS_mode != "features")
      throw Error("--mode must be images or features, got '" + FLAGS_mode + "'");
    options.mode = FLAGS_mode;
  }
  if (FLAGS_threads < 0) throw Error("--threads must be positive");
  if (FLAGS_threads > 0) options.render.threads = FLAGS_threads;
  if (FLAGS_duration < 0.0) throw Error("--duration must not be negative");
  if (FLAGS_duration > 0.0) options.duration = FLAGS_duration;
  if (FLAGS_print_config) {
    std::cout << printConfig("sensors", sensors) << printConfig("sim", options);
    return 0;
  }

  std::cerr << "sirvio_sim: building the " << options.terrain.type << " terrain and sampling the "
            << options.trajectory.type << " trajectory (seed " << FLAGS_seed << ")\n";
  sim::SimulationStream stream(options, sensors, FLAGS_seed);
  const auto& traj = stream.trajectory();
  std::cerr << "  start p_WI = [" << traj.position(0).transpose() << "] m, v_WI = ["
            << traj.velocity().transpose() << "] m/s, " << stream.duration() << " s, "
            << stream.frameCount() << " frames (" << stream.trajectorySample().attempts
            << " sampling attempt(s))\n";

  auto last = std::chrono::steady_clock::now();
  const auto progress = [&](const sim::GenerateProgress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (p.frames != p.total_frames && now - last < std::chrono::milliseconds(500)) return;
    last = now;
    progress_shown = p.frames != p.total_frames;
    std::fprintf(stderr, "\r  %5.1f%%  frame %zu/%zu  %.1f frames/s", 100.0 * p.fraction,
                 p.frames, p.total_frames, p.frames_per_second);
    if (p.frames == p.total_frames) std::fprintf(stderr, "\n");
  };
  const sim::GenerateSummary s =
      sim::generateDataset(stream, FLAGS_seed, FLAGS_out, FLAGS_overwrite, progress);
  std::cerr << "sirvio_sim: wrote " << FLAGS_out << ": " << s.imu << " IMU samples, " << s.ranges
            << " ranges, " << s.frames << (stream.featureMode() ? " track frames (" : " images (")
            << s.wall_seconds << " s wall for " << s.sim_seconds << " s simulated)";
  if (stream.featureMode())
    std::cerr << ", " << s.observations << " observations, " << s.range_features
              << " range features";
  std::cerr << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sirvio::apps::FlagSpellings flags(argc, argv);
  const int stop = sirvio::apps::parseCommandLine(
      flags, "sirvio_sim",
      "sirvio_sim --config FILE --seed S --out DIR [--mode images|features] [--overwrite] "
      "[--threads N] [--duration S] [--print_config] [--set section.key=value ...]",
      "sirvio_sim --config config/canyon_descent.yaml --seed 7 --out /tmp/descent --threads 2 "
      "--set sim.duration=20",
      __FILE__);
  if (stop >= 0) return stop;
  config_sets = flags.sets();
  return sirvio::apps::runReportingErrors("sirvio_sim", run, [] {
    if (progress_shown) std::cerr << "\n";
  });
}

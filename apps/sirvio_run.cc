// sirvio_run: the front-end once and one or more back-ends over a dataset, with error metrics,
// NEES and result files per estimator (docs/eval.md):
//   OUT/<backend>_<lrf_mode>/{estimate.csv, trajectory.tum, errors.csv, diagnostics.csv,
//                             summary.json}
//   OUT/scores.csv     the front-end's range-feature score series (image datasets)
//   OUT/plots/*.png    with --plots (eval/plots/plot_run.py)
// The summary table goes to stdout, progress to stderr. An existing OUT is refused unless
// --overwrite. Thin: flags, config and the choice of back-ends; the run is eval::runPipeline.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "apps/app_support.h"
#include "core/config.h"
#include "core/error.h"
#include "core/ground_truth.h"
#include "core/measurement_source.h"
#include "eval/estimator_factory.h"
#include "eval/pipeline.h"
#include "eval/result_files.h"
#include "sim/simulation.h"
#include "sim/terrain/terrain_factory.h"

DEFINE_string(dataset, "", "dataset folder (SEQ or SEQ/mav0): images, or tracks0/ FrameTracks");
DEFINE_string(config, "", "YAML config: sensors (what the dataset does not give), frontend, "
                          "ekf, sliding and eval sections");
DEFINE_string(backend, "ekf", "ekf | sliding, or a comma list (ekf,sliding)");
DEFINE_string(lrf_mode, "range_feature", "none | facet | range_feature, or a comma list");
DEFINE_string(estimators, "", "explicit backend:lrf_mode pairs instead of --backend x --lrf_mode, "
                              "e.g. ekf:range_feature,sliding:range_feature,ekf:none");
DEFINE_string(out, "", "output folder (refused if it exists, unless --overwrite)");
DEFINE_string(init, "perturbed", "truth | perturbed (the paper's initial errors, from --seed)");
DEFINE_uint64(seed, 1, "seed of the perturbed initial state");
DEFINE_bool(plots, false, "write PNG plots to OUT/plots (python3 + matplotlib)");
DEFINE_bool(overwrite, false, "replace the files of an existing output folder");
DEFINE_bool(use_gyro, true, "seed KLT and RANSAC with the gyro rotation between images");

namespace {

namespace fs = std::filesystem;

std::vector<std::string> config_sets;
sirvio::apps::Progress* progress_bar = nullptr;

std::vector<std::string> splitList(const std::string& text, const char* flag,
                                   const std::vector<std::string>& known) {
  std::vector<std::string> out;
  size_t from = 0;
  for (;;) {
    const size_t comma = text.find(',', from);
    const std::string item = text.substr(from, comma == std::string::npos ? comma : comma - from);
    if (!known.empty() && std::find(known.begin(), known.end(), item) == known.end()) {
      std::string names;
      for (const auto& k : known) names += (names.empty() ? "" : ", ") + k;
      throw sirvio::Error(std::string(flag) + ": unknown value '" + item + "' (known: " + names + ")");
    }
    if (std::find(out.begin(), out.end(), item) == out.end()) out.push_back(item);
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  return out;
}

int run() {
  using namespace sirvio;
  if (FLAGS_dataset.empty() || FLAGS_out.empty() || FLAGS_config.empty())
    throw Error("--dataset, --config and --out are required (see --help)");
  // (backend, mode) pairs: every backend with every mode, or the explicit --estimators list.
  std::vector<std::pair<std::string, std::string>> pairs;
  if (FLAGS_estimators.empty()) {
    for (const auto& b : splitList(FLAGS_backend, "--backend", knownBackends()))
      for (const auto& m : splitList(FLAGS_lrf_mode, "--lrf_mode", knownLrfModes()))
        pairs.emplace_back(b, m);
  } else {
    for (const auto& item : splitList(FLAGS_estimators, "--estimators", {})) {
      const size_t colon = item.find(':');
      if (colon == std::string::npos)
        throw Error("--estimators: expected backend:lrf_mode, got '" + item + "'");
      pairs.emplace_back(splitList(item.substr(0, colon), "--estimators", knownBackends())[0],
                         splitList(item.substr(colon + 1), "--estimators", knownLrfModes())[0]);
    }
  }
  if (FLAGS_init != "truth" && FLAGS_init != "perturbed")
    throw Error("--init: unknown value '" + FLAGS_init + "' (known: truth, perturbed)");
  if (fs::exists(FLAGS_out) && !FLAGS_overwrite)
    throw Error(FLAGS_out, 0, "exists; pass --overwrite to replace its files");

  const ConfigFile config = apps::loadConfig(FLAGS_config, config_sets);
  SensorOptions sensor_defaults;
  config.read("sensors", sensor_defaults);
  PipelineOptions options;
  config.read("frontend", options.frontend);
  options.frontend.validate(config.file());
  config.read("eval", options.eval);
  options.out_dir = FLAGS_out;
  options.overwrite = FLAGS_overwrite;
  options.init = FLAGS_init;
  options.seed = FLAGS_seed;
  options.use_gyro = FLAGS_use_gyro;

  DatasetSource source(FLAGS_dataset, sensor_defaults);
  const DatasetReader& reader = source.reader();
  if (!reader.hasGroundTruth())
    throw Error(FLAGS_dataset, 0,
                "has no ground truth (mav0/state_groundtruth_estimate0/data.csv): sirvio_run needs "
                "it for the initial state and the errors");
  if (!reader.hasRange()) {
    std::vector<std::pair<std::string, std::string>> visual;
    for (const auto& [b, m] : pairs) {
      if (m != "none")
        std::fprintf(stderr,
                     "sirvio_run: %s has no lrf0/ (no LRF readings): %s runs visual-only "
                     "(lrf mode none) instead of %s\n",
                     FLAGS_dataset.c_str(), b.c_str(), m.c_str());
      if (std::find(visual.begin(), visual.end(), std::make_pair(b, std::string("none"))) ==
          visual.end())
        visual.emplace_back(b, "none");
    }
    pairs = visual;
  }
  const GroundTruth truth(reader.groundTruth(), FLAGS_dataset);

  std::vector<EstimatorRun> estimators;
  for (const auto& [b, m] : pairs)
    estimators.push_back({b, m, makeEstimator(b, m, config, reader.sensors())});

  // A simulated dataset says where it came from: the facet estimators' true planarity error
  // (the paper's Fig. 8) needs its terrain.
  const bool any_facet = std::any_of(pairs.begin(), pairs.end(),
                                     [](const auto& p) { return p.second == "facet"; });
  const fs::path sim_yaml = fs::path(FLAGS_dataset).filename() == "mav0"
                                ? fs::path(FLAGS_dataset).parent_path() / "sim.yaml"
                                : fs::path(FLAGS_dataset) / "sim.yaml";
  if (any_facet && fs::is_regular_file(sim_yaml)) {
    sim::SimOptions sim;
    ConfigFile::load(sim_yaml.string()).read("sim", sim);
    std::fprintf(stderr, "sirvio_run: %s: building the %s terrain for the facet planarity error\n",
                 sim_yaml.string().c_str(), sim.terrain.type.c_str());
    options.terrain = sim::makeTerrain(sim.terrain);
  }
  std::fprintf(stderr, "sirvio_run: %zu %s, %zu estimator(s), --init %s --seed %llu\n",
               source.frameCount(), source.yieldsTracks() ? "track frames" : "images",
               estimators.size(), FLAGS_init.c_str(),
               static_cast<unsigned long long>(FLAGS_seed));
  apps::Progress progress(source.frameCount(), options.eval.progress_every);
  progress_bar = &progress;
  options.progress = [&](size_t done, size_t total, const std::string& note) {
    progress.update(done, note);
  };
  const PipelineResult result = runPipeline(source, reader.sensors(), truth, estimators, options);
  progress.finish();
  progress_bar = nullptr;

  std::printf("%s", summaryTable(result.runs).c_str());
  std::printf("%zu frames in %.1f s; results in %s\n", result.frames, result.wall_seconds,
              FLAGS_out.c_str());
  if (FLAGS_plots) {
    const std::string command = "/usr/bin/python3 '" SIRVIO_SOURCE_DIR
                                "/eval/plots/plot_run.py' '" + FLAGS_out + "'";
    if (std::system(command.c_str()) != 0)
      throw Error("plotting failed: " + command);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  sirvio::apps::FlagSpellings flags(argc, argv);
  const int stop = sirvio::apps::parseCommandLine(
      flags, "sirvio_run",
      "sirvio_run --dataset DIR --config FILE --backend ekf|sliding[,..] "
      "--lrf-mode none|facet|range_feature[,..] --out DIR [--init truth|perturbed --seed S] "
      "[--estimators b:m,..] [--set section.key=value ...] [--plots] [--overwrite]",
      "sirvio_run --dataset build/demo/descent --config config/mahd.yaml --backend ekf,sliding "
      "--lrf-mode range_feature,none --init perturbed --seed 3 --out /tmp/run --plots",
      __FILE__);
  if (stop >= 0) return stop;
  config_sets = flags.sets();
  return sirvio::apps::runReportingErrors("sirvio_run", run, [] {
    if (progress_bar) progress_bar->finish();
  });
}

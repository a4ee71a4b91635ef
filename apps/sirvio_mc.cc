// sirvio_mc: the paper's Monte Carlo (docs/eval.md "Monte Carlo"), sharded and resumable.
//   sirvio_mc --config FILE --runs N --seed S --out DIR [--mode images|features]
//             [--estimators ekf_none,...] [--shard i/n] [--threads T] [--keep-datasets]
//             [--set section.key=value ...]
//   sirvio_mc merge OUT DIR...   combine shards (refuses another config or seed)
//   sirvio_mc report DIR         summary.csv, summary.md, nees_v.csv, plots/ (also run at
//                                the end of a complete Monte Carlo)
// Progress over runs on stderr; each finished run's log line (which estimator diverged and
// why) goes to DIR/log.txt and DIR/runs/<k>/run.log.
#include <gflags/gflags.h>
#include <glog/logging.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "apps/app_support.h"
#include "core/error.h"
#include "eval/monte_carlo.h"
#include "eval/monte_carlo_report.h"

DEFINE_string(config, "", "YAML config: sensors, sim (the descent), frontend, ekf, sliding, eval");
DEFINE_uint64(runs, 0, "number of runs N of the whole Monte Carlo (all shards together)");
DEFINE_uint64(seed, 1, "Monte Carlo seed S: run k's descent and estimator start derive from (S, k)");
DEFINE_string(out, "", "output folder; an existing one of the same Monte Carlo is resumed");
DEFINE_string(mode, "images", "images (render on the fly, front-end) | features (no rendering)");
DEFINE_string(estimators, "ekf_none,ekf_facet,ekf_range_feature,sliding_none,sliding_facet,"
                          "sliding_range_feature",
              "comma list of <backend>_<lrf_mode>");
DEFINE_string(shard, "0/1", "i/n: run only the runs k with k % n == i (0 <= i < n)");
DEFINE_int32(threads, 1, "runs in parallel (the numbers do not depend on it)");
DEFINE_bool(keep_datasets, false, "also write each run's dataset to DIR/runs/<k>/dataset/");
DEFINE_bool(plots, true, "write the report's PNG plots (python3 + matplotlib)");
DEFINE_bool(overwrite, false, "merge: replace an existing OUT");

namespace {

std::vector<std::string> config_sets;
std::vector<std::string> positional;
sirvio::apps::Progress* progress_bar = nullptr;

void report(const std::string& dir) {
  const auto rows = sirvio::writeMonteCarloReport(dir);
  std::ifstream md(dir + "/summary.md");
  std::printf("%s", std::string(std::istreambuf_iterator<char>(md), {}).c_str());
  if (FLAGS_plots) {
    const std::string command = "/usr/bin/python3 '" SIRVIO_SOURCE_DIR
                                "/eval/plots/plot_mc.py' '" + dir + "'";
    if (std::system(command.c_str()) != 0) throw sirvio::Error("plotting failed: " + command);
  }
}

int run() {
  using namespace sirvio;
  if (!positional.empty()) {
    if (positional[0] == "report") {
      if (positional.size() != 2) throw Error("usage: sirvio_mc report DIR");
      report(positional[1]);
      return 0;
    }
    if (positional[0] == "merge") {
      if (positional.size() < 3) throw Error("usage: sirvio_mc merge OUT DIR...");
      mergeMonteCarlo(positional[1], {positional.begin() + 2, positional.end()}, FLAGS_overwrite);
      std::fprintf(stderr, "sirvio_mc: merged %zu shards into %s\n", positional.size() - 2,
                   positional[1].c_str());
      report(positional[1]);
      return 0;
    }
    throw Error("unknown command '" + positional[0] + "' (merge, report, or flags to run)");
  }
  if (FLAGS_config.empty() || FLAGS_out.empty() || FLAGS_runs == 0)
    throw Error("--config, --runs and --out are required (see --help)");
  if (FLAGS_mode != "images" && FLAGS_mode != "features")
    throw Error("--mode: unknown value '" + FLAGS_mode + "' (images or features)");

  const ConfigFile config = apps::loadConfig(FLAGS_config, config_sets);
  MonteCarloSpec spec;
  spec.seed = FLAGS_seed;
  spec.runs = FLAGS_runs;
  spec.mode = FLAGS_mode;
  std::stringstream list(FLAGS_estimators);
  for (std::string item; std::getline(list, item, ',');) {
    splitEstimatorName(item);
    spec.estimators.push_back(item);
  }
  spec.config_yaml = YAML::Dump(config.root()) + "\n";

  MonteCarloOptions options;
  options.out_dir = FLAGS_out;
  std::tie(options.shard_index, options.shard_count) = parseShard(FLAGS_shard);
  options.threads = FLAGS_threads;
  options.keep_datasets = FLAGS_keep_datasets;
  size_t in_shard = 0;
  for (size_t k = options.shard_index; k < spec.runs; k += options.shard_count) ++in_shard;
  // Over the runs still to do (a resumed Monte Carlo skips the finished ones).
  size_t todo = 0;
  for (size_t k = options.shard_index; k < spec.runs; k += options.shard_count)
    todo += !runComplete(FLAGS_out, k);
  apps::Progress progress(todo, 1, "run");
  progress_bar = &progress;
  options.progress = [&](size_t done, size_t, const std::string& line) {
    if (line.find("DIVERGED") != std::string::npos || line.find("FAILED") != std::string::npos) {
      progress.finish();
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    progress.update(done, "");
  };
  std::fprintf(stderr, "sirvio_mc: %zu runs (shard %zu/%zu: %zu), %zu estimators, %s mode, "
               "%d thread(s) -> %s\n", spec.runs, options.shard_index, options.shard_count,
               in_shard, spec.estimators.size(), spec.mode.c_str(), options.threads,
               FLAGS_out.c_str());
  const MonteCarloResult result = runMonteCarlo(spec, options);
  progress.finish();
  progress_bar = nullptr;
  std::fprintf(stderr, "sirvio_mc: %zu runs done, %zu already finished, %zu failed in %.1f s\n",
               result.runs_done, result.runs_skipped, result.runs_failed, result.wall_seconds);
  if (result.runs_failed > 0)
    throw Error(std::to_string(result.runs_failed) + " run(s) failed (see " + FLAGS_out +
                "/log.txt); rerun the same command to retry them");
  bool complete = true;
  for (size_t k = 0; k < spec.runs; ++k) complete = complete && runComplete(FLAGS_out, k);
  if (complete) report(FLAGS_out);
  else std::fprintf(stderr, "sirvio_mc: other shards' runs missing; merge, then report\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  sirvio::apps::FlagSpellings flags(argc, argv);
  const int stop = sirvio::apps::parseCommandLine(
      flags, "sirvio_mc",
      "sirvio_mc --config FILE --runs N --seed S --out DIR [--mode images|features] "
      "[--estimators ekf_none,...] [--shard i/n] [--threads T] [--keep-datasets] "
      "[--set section.key=value ...]\n       sirvio_mc merge OUT DIR... [--overwrite]\n"
      "       sirvio_mc report DIR",
      "sirvio_mc --config config/experiments/montecarlo.yaml --runs 100 --seed 1 "
      "--mode features --threads 2 --out /tmp/mc",
      __FILE__, true);
  if (stop >= 0) return stop;
  config_sets = flags.sets();
  for (int i = 1; i < *flags.argc(); ++i) positional.push_back((*flags.argv())[i]);
  return sirvio::apps::runReportingErrors("sirvio_mc", run, [] {
    if (progress_bar) progress_bar->finish();
  });
}

#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/config.h"

// The paper's Monte Carlo (Sec. V, docs/eval.md "Monte Carlo"): N simulated descents, each
// drawn from the run seed S and its index k alone, each fed to every selected estimator.
//
// DIR/manifest.txt   what identifies the Monte Carlo (seed, runs, mode, estimators)
// DIR/config.yaml    the effective config (file plus --set), the rest of its identity
// DIR/runs/<k>/      one run in sirvio_run's format (<estimator>/{estimate.csv, ...}, and
//                    scores.csv in image mode) plus run.csv (one row per estimator, the
//                    numbers the report needs), cpu_seconds.csv (the CPU seconds of the
//                    run's thread by stage: render_s, sim_s, frontend_s, <estimator>_s...,
//                    other_s, total_s) and run.log. It is written under
//                    DIR/runs/.partial-<k>/ and renamed when complete, so a run directory
//                    either holds a whole run or does not exist.
// DIR/log.txt        one line per finished run: which estimator diverged and why.
namespace sirvio {

// What makes two Monte Carlo outputs the same experiment (shards of one Monte Carlo must
// agree on all of it).
struct MonteCarloSpec {
  uint64_t seed = 1;
  size_t runs = 0;
  std::string mode = "images";            // images | features
  std::vector<std::string> estimators;    // <backend>_<lrf_mode>, e.g. ekf_range_feature
  std::string config_yaml;                // the effective config, as YAML text

  std::string manifest() const;
  // Reads DIR/manifest.txt and DIR/config.yaml; Error naming the file when missing or bad.
  static MonteCarloSpec read(const std::string& dir);
};

struct MonteCarloOptions {
  std::string out_dir;
  size_t shard_index = 0, shard_count = 1;  // --shard i/n: runs k with k % n == i
  int threads = 1;                          // runs in parallel
  bool keep_datasets = false;               // also write DIR/runs/<k>/dataset/ (sirvio_sim's)
  // Called after every finished run (under a lock) with runs done, runs to do, and its log line.
  std::function<void(size_t, size_t, const std::string&)> progress;
};

struct MonteCarloResult {
  size_t runs_in_shard = 0, runs_done = 0, runs_skipped = 0, runs_failed = 0;
  double wall_seconds = 0.0;
};

inline constexpr const char* kCpuFile = "cpu_seconds.csv";  // in each run directory

const std::vector<std::string>& allEstimatorNames();  // the six backend_mode pairs
// "ekf_range_feature" -> {"ekf", "range_feature"}; Error for an unknown name.
std::pair<std::string, std::string> splitEstimatorName(const std::string& name);

// The seeds of run k of Monte Carlo seed S: its descent (the simulator's run seed: trajectory,
// IMU, LRF, image or pixel noise) and its estimator start (the perturbed prior).
uint64_t descentSeed(uint64_t seed, size_t k);
uint64_t initSeed(uint64_t seed, size_t k);

// "i/n" -> (i, n), 0 <= i < n; Error otherwise.
std::pair<size_t, size_t> parseShard(const std::string& text);

// Runs the shard's runs not yet finished in DIR. A new DIR gets the manifest; an existing
// one must hold the same spec (Error otherwise, nothing touched). Finished runs are kept,
// half-written ones (.partial-<k>) are redone; a DIR/runs/<k> without its run.csv is a
// corrupt run: Error naming it, before anything runs.
MonteCarloResult runMonteCarlo(const MonteCarloSpec& spec, const MonteCarloOptions& options);

// The run directory of k, and whether it holds a complete run (Error when it exists but is
// incomplete).
std::string runDir(const std::string& dir, size_t k);
bool runComplete(const std::string& dir, size_t k);

// Copies the runs of the shard directories into OUT (which must not exist unless overwrite).
// Error when the shards disagree on their spec, a run is in two shards, or a run is missing.
void mergeMonteCarlo(const std::string& out_dir, const std::vector<std::string>& shard_dirs,
                     bool overwrite);

}  // namespace sirvio

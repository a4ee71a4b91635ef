// The Monte Carlo runner end to end on a short feature-level slice of the MAHD descent:
// every estimator, the report against the run files, shards merged byte for byte, threads,
// resume after a killed run, and bad input.
#include "eval/monte_carlo.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/core/utility.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.h"
#include "eval/monte_carlo_report.h"

namespace sirvio {
namespace {

namespace fs = std::filesystem;

// 5 s of a descent from 1500 m: 50 frames per run, enough for tracks to mature and for
// range features to be made. The smoother's solves are bounded by iterations, not by time.
const char* kConfig = R"(
sim:
  duration: 5
  trajectory:
    type: mahd_descent
    start_altitude: 1500
sliding:
  max_solver_time: 1000  # iterations bound the solves: a wall-clock budget is not reproducible
)";

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

MonteCarloSpec spec(size_t runs, uint64_t seed = 5,
                    std::vector<std::string> estimators = allEstimatorNames()) {
  MonteCarloSpec s;
  s.seed = seed;
  s.runs = runs;
  s.mode = "features";
  s.estimators = std::move(estimators);
  s.config_yaml = kConfig;
  return s;
}

MonteCarloOptions options(const fs::path& dir, size_t shard = 0, size_t shards = 1,
                          int threads = 1) {
  MonteCarloOptions o;
  o.out_dir = dir.string();
  o.shard_index = shard;
  o.shard_count = shards;
  o.threads = threads;
  return o;
}

// The files of a run that hold numbers (diagnostics.csv, summary.json and run.csv also hold
// wall-clock timings, which differ between any two executions).
const char* kNumberFiles[] = {"estimate.csv", "errors.csv", "trajectory.tum"};

void expectSameNumbers(const fs::path& a, const fs::path& b, size_t runs,
                       const std::vector<std::string>& estimators) {
  for (size_t k = 0; k < runs; ++k)
    for (const auto& e : estimators)
      for (const char* f : kNumberFiles) {
        const fs::path pa = fs::path(runDir(a.string(), k)) / e / f;
        const fs::path pb = fs::path(runDir(b.string(), k)) / e / f;
        ASSERT_TRUE(fs::exists(pa)) << pa;
        EXPECT_EQ(readFile(pa), readFile(pb)) << pa << " vs " << pb;
      }
}

// |e_v| of the last row of an errors.csv.
double lastVelocityError(const fs::path& errors) {
  std::ifstream in(errors);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  std::stringstream s(last);
  std::string field;
  double sq = 0.0;
  for (int i = 0; std::getline(s, field, ','); ++i)
    if (i >= 4 && i <= 6) sq += std::stod(field) * std::stod(field);
  return std::sqrt(sq);
}

class MonteCarloTest : public ::testing::Test {
 protected:
  // The unsharded 5-run Monte Carlo with every estimator, made once for the suite.
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() /
                         ("sirvio_mc_test_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    fs::create_directories(*root_);
    const MonteCarloResult r = runMonteCarlo(spec(5), options(*root_ / "full"));
    ASSERT_EQ(r.runs_done, 5u);
    ASSERT_EQ(r.runs_failed, 0u);
    rows_ = new std::vector<EstimatorMonteCarloSummary>(
        writeMonteCarloReport((*root_ / "full").string()));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
    delete rows_;
  }
  static fs::path* root_;
  static std::vector<EstimatorMonteCarloSummary>* rows_;
};
fs::path* MonteCarloTest::root_ = nullptr;
std::vector<EstimatorMonteCarloSummary>* MonteCarloTest::rows_ = nullptr;

TEST_F(MonteCarloTest, EveryEstimatorWritesEveryRunAndTheReportMatchesTheRunFiles) {
  const fs::path dir = *root_ / "full";
  for (size_t k = 0; k < 5; ++k) {
    EXPECT_TRUE(fs::exists(fs::path(runDir(dir.string(), k)) / "run.log"));
    for (const auto& e : allEstimatorNames())
      for (const char* f : {"estimate.csv", "errors.csv", "trajectory.tum", "diagnostics.csv",
                            "summary.json"})
        EXPECT_TRUE(fs::exists(fs::path(runDir(dir.string(), k)) / e / f)) << k << " " << e << f;
  }
  // Each run draws its own descent and start.
  EXPECT_NE(readFile(fs::path(runDir(dir.string(), 0)) / "ekf_none" / "estimate.csv"),
            readFile(fs::path(runDir(dir.string(), 1)) / "ekf_none" / "estimate.csv"));

  const std::string csv = readFile(dir / "summary.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "estimator,runs,diverged,final_vel_err_mean,final_vel_err_std,final_vel_err_max,"
            "vel_rmse_mean,nees_v_mean,nees_v_in_band,ms_per_frame");
  ASSERT_EQ(rows_->size(), 6u);
  for (const auto& row : *rows_) {
    SCOPED_TRACE(row.estimator);
    EXPECT_EQ(row.runs, 5u);
    // The report's final errors are the last rows of the runs' errors.csv.
    double mean = 0.0, max = 0.0;
    for (size_t k = 0; k < 5; ++k) {
      const double e = lastVelocityError(fs::path(runDir(dir.string(), k)) / row.estimator /
                                         "errors.csv");
      mean += e / 5.0;
      max = std::max(max, e);
    }
    EXPECT_NEAR(row.final_vel_err_mean, mean, 1e-9 * (1.0 + mean));
    EXPECT_NEAR(row.final_vel_err_max, max, 1e-9 * (1.0 + max));
    EXPECT_GT(row.final_vel_err_std, 0.0);
    EXPECT_GE(row.nees_v_in_band, 0.0);
    EXPECT_LE(row.nees_v_in_band, 1.0);
    EXPECT_GT(row.ms_per_frame, 0.0);
    // The start is 15 m/s 1-sigma off horizontally: a 5 s slice cannot have made it worse
    // than several sigma unless something is broken.
    EXPECT_LT(row.vel_rmse_mean, 60.0);
  }
  EXPECT_TRUE(fs::exists(dir / "summary.md"));
  EXPECT_TRUE(fs::exists(dir / "nees_v.csv"));
}

// The columns and one run's values of DIR/runs/<k>/cpu_seconds.csv.
std::vector<std::pair<std::string, double>> cpuSeconds(const fs::path& dir, size_t k) {
  std::istringstream in(readFile(fs::path(runDir(dir.string(), k)) / kCpuFile));
  std::string header, values, name, value;
  std::getline(in, header);
  std::getline(in, values);
  std::stringstream h(header), v(values);
  std::vector<std::pair<std::string, double>> out;
  while (std::getline(h, name, ',') && std::getline(v, value, ','))
    out.emplace_back(name, std::stod(value));
  return out;
}

double column(const std::vector<std::pair<std::string, double>>& cpu, const std::string& name) {
  for (const auto& [n, x] : cpu)
    if (n == name) return x;
  ADD_FAILURE() << "no column " << name;
  return NAN;
}

// Every stage's CPU seconds add up to the run's: the parts are disjoint slices of its thread.
void expectCpuSplitAddsUp(const std::vector<std::pair<std::string, double>>& cpu,
                          const std::vector<std::string>& estimators) {
  std::vector<std::string> names = {"render_s", "sim_s", "frontend_s"};
  for (const auto& e : estimators) names.push_back(e + "_s");
  names.push_back("other_s");
  names.push_back("total_s");
  ASSERT_EQ(cpu.size(), names.size());
  double sum = 0.0;
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(cpu[i].first, names[i]);
    EXPECT_GE(cpu[i].second, -1e-6) << names[i];
    if (i + 1 < names.size()) sum += cpu[i].second;
  }
  EXPECT_NEAR(sum, cpu.back().second, 1e-6);
}

TEST_F(MonteCarloTest, EveryRunSplitsItsCpuTimeByStage) {
  for (size_t k = 0; k < 5; ++k) {
    const auto cpu = cpuSeconds(*root_ / "full", k);
    expectCpuSplitAddsUp(cpu, allEstimatorNames());
    // Features mode renders nothing and has no front-end; the simulation and every
    // estimator do some work.
    EXPECT_EQ(column(cpu, "render_s"), 0.0);
    EXPECT_EQ(column(cpu, "frontend_s"), 0.0);
    EXPECT_GT(column(cpu, "sim_s"), 0.0);
    for (const auto& e : allEstimatorNames()) EXPECT_GT(column(cpu, e + "_s"), 0.0) << e;
  }
  const std::string md = readFile(*root_ / "full" / "summary.md");
  EXPECT_NE(md.find("## CPU seconds per run"), std::string::npos);
  EXPECT_NE(md.find("| sliding_range_feature_s |"), std::string::npos);
}

TEST(MonteCarloImages, RenderAndFrontEndTimesAreMeasured) {
  const fs::path dir = fs::temp_directory_path() /
                       ("sirvio_mc_images_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  MonteCarloSpec s = spec(1, 3, {"ekf_range_feature"});
  s.mode = "images";
  // 1 s (10 frames) at 1500 m; the images are rendered and tracked.
  s.config_yaml = "sim:\n  duration: 1\n  trajectory:\n    type: mahd_descent\n"
                  "    start_altitude: 1500\n";
  ASSERT_EQ(runMonteCarlo(s, options(dir)).runs_done, 1u);
  const auto cpu = cpuSeconds(dir, 0);
  expectCpuSplitAddsUp(cpu, s.estimators);
  // Ten 640x480 frames cost well over a millisecond each to render and to track.
  EXPECT_GT(column(cpu, "render_s"), 0.01);
  EXPECT_GT(column(cpu, "frontend_s"), 0.005);
  EXPECT_GT(column(cpu, "ekf_range_feature_s"), 0.0);
  fs::remove_all(dir);
}

TEST_F(MonteCarloTest, TwoShardsMergeToTheUnshardedRunAndThreadsChangeNothing) {
  const auto s = spec(5);
  runMonteCarlo(s, options(*root_ / "shard0", 0, 2));
  const int opencv_threads = cv::getNumThreads();
  runMonteCarlo(s, options(*root_ / "shard1", 1, 2, 2));  // two threads
  // Runs in parallel keep OpenCV to one thread each, and give its setting back at the end.
  EXPECT_EQ(cv::getNumThreads(), opencv_threads);
  EXPECT_TRUE(fs::exists(fs::path(runDir((*root_ / "shard0").string(), 2))));
  EXPECT_FALSE(fs::exists(fs::path(runDir((*root_ / "shard0").string(), 1))));
  mergeMonteCarlo((*root_ / "merged").string(),
                  {(*root_ / "shard1").string(), (*root_ / "shard0").string()}, false);
  EXPECT_EQ(readFile(*root_ / "merged" / "manifest.txt"), readFile(*root_ / "full" / "manifest.txt"));
  EXPECT_EQ(readFile(*root_ / "merged" / "config.yaml"), readFile(*root_ / "full" / "config.yaml"));
  expectSameNumbers(*root_ / "merged", *root_ / "full", 5, s.estimators);
  // The merge copies the shards' runs byte for byte, timings included.
  for (const char* f : {"run.csv", "run.log"})
    EXPECT_EQ(readFile(fs::path(runDir((*root_ / "merged").string(), 3)) / f),
              readFile(fs::path(runDir((*root_ / "shard1").string(), 3)) / f));
  const auto merged = writeMonteCarloReport((*root_ / "merged").string());
  for (size_t i = 0; i < merged.size(); ++i) {
    EXPECT_EQ(merged[i].final_vel_err_mean, (*rows_)[i].final_vel_err_mean);
    EXPECT_EQ(merged[i].nees_v_mean, (*rows_)[i].nees_v_mean);
    EXPECT_EQ(merged[i].nees_v_in_band, (*rows_)[i].nees_v_in_band);
    EXPECT_EQ(merged[i].diverged, (*rows_)[i].diverged);
  }
  // An existing output is kept.
  EXPECT_THROW(mergeMonteCarlo((*root_ / "merged").string(), {(*root_ / "shard0").string()}, false),
               Error);
  EXPECT_TRUE(fs::exists(fs::path(runDir((*root_ / "merged").string(), 4))));
}

TEST_F(MonteCarloTest, ResumeRecomputesOnlyTheUnfinishedRun) {
  const fs::path dir = *root_ / "resume";
  const auto s = spec(3, 5, {"ekf_range_feature", "sliding_range_feature"});
  runMonteCarlo(s, options(dir));
  // What a kill during run 2 leaves: runs 0 and 1 complete, run 2 half-written.
  const std::string run2 = readFile(fs::path(runDir(dir.string(), 2)) / "ekf_range_feature" /
                                    "estimate.csv");
  fs::rename(runDir(dir.string(), 2), dir / "runs" / ".partial-2");
  fs::remove(dir / "runs" / ".partial-2" / "run.csv");
  std::ofstream(dir / "runs" / ".partial-2" / "ekf_range_feature" / "estimate.csv") << "half";
  // Marks that would vanish if a finished run were recomputed.
  for (size_t k : {0, 1}) std::ofstream(fs::path(runDir(dir.string(), k)) / "kept") << k;

  const MonteCarloResult r = runMonteCarlo(s, options(dir));
  EXPECT_EQ(r.runs_skipped, 2u);
  EXPECT_EQ(r.runs_done, 1u);
  for (size_t k : {0, 1}) EXPECT_TRUE(fs::exists(fs::path(runDir(dir.string(), k)) / "kept"));
  EXPECT_FALSE(fs::exists(dir / "runs" / ".partial-2"));
  EXPECT_EQ(readFile(fs::path(runDir(dir.string(), 2)) / "ekf_range_feature" / "estimate.csv"),
            run2);
  // A second resume has nothing to do.
  EXPECT_EQ(runMonteCarlo(s, options(dir)).runs_done, 0u);
}

TEST_F(MonteCarloTest, BadInputGetsAClearErrorAndLosesNoRun) {
  const fs::path dir = *root_ / "bad";
  const auto s = spec(2, 5, {"ekf_none"});
  runMonteCarlo(s, options(dir));
  const std::string kept = readFile(fs::path(runDir(dir.string(), 0)) / "ekf_none" / "errors.csv");
  const auto expectError = [](const std::function<void()>& f, const std::string& words) {
    try {
      f();
      ADD_FAILURE() << "no error; expected one saying '" << words << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  // The same folder with another seed or another config.
  expectError([&] { runMonteCarlo(spec(2, 6, {"ekf_none"}), options(dir)); }, "another Monte Carlo");
  auto other = s;
  other.config_yaml += "eval:\n  divergence_final_velocity_error: 3\n";
  expectError([&] { runMonteCarlo(other, options(dir)); }, "another config");
  // Shards of different Monte Carlos do not merge.
  runMonteCarlo(spec(2, 6, {"ekf_none"}), options(*root_ / "bad_seed", 1, 2));
  expectError([&] {
    mergeMonteCarlo((*root_ / "bad_merge").string(), {dir.string(), (*root_ / "bad_seed").string()},
                    false);
  }, "another config or seed");
  EXPECT_FALSE(fs::exists(*root_ / "bad_merge"));
  // A missing run, an unknown estimator, a bad shard.
  fs::create_directories(*root_ / "half");
  expectError([&] { writeMonteCarloReport((*root_ / "half").string()); }, "manifest.txt");
  expectError([&] { splitEstimatorName("ekf_lidar"); }, "unknown estimator");
  expectError([&] { parseShard("2/2"); }, "i/n");
  // A corrupt run directory (no run.csv) is named, and neither deleted nor recomputed.
  fs::remove(fs::path(runDir(dir.string(), 1)) / "run.csv");
  expectError([&] { runMonteCarlo(s, options(dir)); }, "corrupt run");
  expectError([&] { writeMonteCarloReport(dir.string()); }, "corrupt run");
  EXPECT_TRUE(fs::exists(fs::path(runDir(dir.string(), 1)) / "ekf_none" / "estimate.csv"));
  EXPECT_EQ(readFile(fs::path(runDir(dir.string(), 0)) / "ekf_none" / "errors.csv"), kept);
  // A missing config file.
  expectError([&] { ConfigFile::load((*root_ / "nope.yaml").string()); }, "nope.yaml");
}

}  // namespace
}  // namespace sirvio

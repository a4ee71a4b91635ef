// sirvio_mc from the command line on a tiny feature-level Monte Carlo (2 runs of 2 s, two
// EKF estimators, no plots): run, two shards, merge, report, progress over runs, and the
// error paths (missing config, shards of another seed, an existing out dir, a bad shard, an
// unknown estimator), each a clear message, a non-zero exit and no lost result.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test/support/run_program.h"

namespace {

namespace fs = std::filesystem;

using Result = sirvio::test::ProgramResult;

Result runMc(const std::string& args) {
  return sirvio::test::runProgram(SIRVIO_MC_BINARY, args + " --plots=false");
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// summary.csv without its last column (ms_per_frame: wall-clock time, differs between runs).
std::string summaryWithoutTimes(const fs::path& p) {
  std::istringstream in(readFile(p));
  std::string out;
  for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

bool contains(const std::string& text, const std::string& words) {
  return text.find(words) != std::string::npos;
}

// The files of the two runs' estimators that hold numbers are equal byte for byte (the
// others hold wall-clock timings), and so are the report's numbers.
void expectSameNumbers(const fs::path& a, const fs::path& b) {
  for (const char* k : {"0", "1"})
    for (const char* e : {"ekf_none", "ekf_range_feature"})
      for (const char* f : {"estimate.csv", "errors.csv", "trajectory.tum"}) {
        ASSERT_TRUE(fs::exists(a / "runs" / k / e / f)) << a / "runs" / k / e / f;
        EXPECT_EQ(readFile(a / "runs" / k / e / f), readFile(b / "runs" / k / e / f))
            << a / "runs" / k / e / f;
      }
  EXPECT_EQ(readFile(a / "nees_v.csv"), readFile(b / "nees_v.csv"));
  EXPECT_EQ(summaryWithoutTimes(a / "summary.csv"), summaryWithoutTimes(b / "summary.csv"));
}

// 2 s (21 frames) of a MAHD descent from 1500 m over flat ground (the canyon's terrain
// would take seconds to build in every one of the program's runs).
const char* kConfig = R"(
sim:
  duration: 2
  terrain:
    type: flat
  trajectory:
    type: mahd_descent
    start_altitude: 1500
)";

class SirvioMcTest : public ::testing::Test {
 protected:
  // CTest runs every test case in its own process: the folder is per process.
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() /
                         ("sirvio_mc_cli_test_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    fs::create_directories(*root_);
    std::ofstream(*root_ / "tiny.yaml") << kConfig;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  // The flags of the Monte Carlo, seed S, into DIR.
  static std::string mc(const std::string& dir, int seed = 5) {
    return "--config " + (*root_ / "tiny.yaml").string() + " --runs 2 --seed " +
           std::to_string(seed) +
           " --mode features --estimators ekf_none,ekf_range_feature --out " +
           (*root_ / dir).string();
  }
  static fs::path path(const std::string& name) { return *root_ / name; }
  static fs::path* root_;
};
fs::path* SirvioMcTest::root_ = nullptr;

TEST_F(SirvioMcTest, ShardsMergeToTheUnshardedRunAndTheReportHasTheIssuesHeader) {
  Result r = runMc(mc("full"));
  ASSERT_EQ(r.code, 0) << r.out;
  // Off a terminal the progress counts runs, with an ETA.
  EXPECT_TRUE(contains(r.out, "run 2/2")) << r.out;
  EXPECT_TRUE(contains(r.out, "ETA")) << r.out;
  EXPECT_FALSE(contains(r.out, "frame 2/2")) << r.out;
  EXPECT_TRUE(contains(r.out, "| ekf_range_feature |")) << r.out;  // summary.md on stdout
  const std::string csv = readFile(path("full") / "summary.csv");
  std::istringstream rows(csv);
  std::string header, row;
  std::getline(rows, header);
  EXPECT_EQ(header, "estimator,runs,diverged,final_vel_err_mean,final_vel_err_std,"
                    "final_vel_err_max,vel_rmse_mean,nees_v_mean,nees_v_in_band,ms_per_frame");
  std::getline(rows, row);
  EXPECT_EQ(row.rfind("ekf_none,2,", 0), 0u) << csv;
  std::getline(rows, row);
  EXPECT_EQ(row.rfind("ekf_range_feature,2,", 0), 0u) << csv;

  for (const char* shard : {"0/2", "1/2"}) {
    r = runMc(mc(std::string("shard") + shard[0]) + " --shard " + shard);
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_TRUE(contains(r.out, "run 1/1")) << r.out;
    EXPECT_TRUE(contains(r.out, "other shards' runs missing")) << r.out;
  }
  EXPECT_TRUE(fs::exists(path("shard0") / "runs" / "0" / "run.csv"));
  EXPECT_FALSE(fs::exists(path("shard0") / "runs" / "1"));
  EXPECT_FALSE(fs::exists(path("shard0") / "summary.csv"));

  r = runMc("merge " + path("merged").string() + " " + path("shard1").string() + " " +
            path("shard0").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "merged 2 shards")) << r.out;
  expectSameNumbers(path("merged"), path("full"));

  // `report` rewrites the report from the run folders alone: the same numbers.
  fs::remove(path("merged") / "summary.csv");
  r = runMc("report " + path("merged").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(summaryWithoutTimes(path("merged") / "summary.csv"),
            summaryWithoutTimes(path("full") / "summary.csv"));

  // A merge into an existing folder is refused and keeps it.
  const std::string kept = readFile(path("merged") / "runs" / "1" / "ekf_none" / "errors.csv");
  r = runMc("merge " + path("merged").string() + " " + path("shard0").string() + " " +
            path("shard1").string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "exists; pass --overwrite")) << r.out;
  EXPECT_EQ(readFile(path("merged") / "runs" / "1" / "ekf_none" / "errors.csv"), kept);
}

// eval/slurm/submit.sh and montecarlo.sbatch without a scheduler: test/apps/fake_sbatch.sh
// stands in for sbatch and runs each job at once as Slurm would.
TEST_F(SirvioMcTest, SlurmScriptsRunThroughAStandInSbatch) {
  ASSERT_EQ(runMc(mc("full")).code, 0);
  fs::create_directories(path("bin"));
  fs::create_symlink(SIRVIO_SOURCE_DIR "/test/apps/fake_sbatch.sh", path("bin") / "sbatch");
  const std::string submit =
      "PATH=" + path("bin").string() + ":$PATH FAKE_SBATCH_LOG=" + path("sbatch.log").string() +
      " SIRVIO_MC=" SIRVIO_MC_BINARY " SIRVIO_MERGE_ARGS=--plots=false bash " SIRVIO_SOURCE_DIR
      "/eval/slurm/submit.sh " + (*root_ / "tiny.yaml").string() + " 2 5 " +
      path("slurm").string() + " 2 --mode features --estimators ekf_none,ekf_range_feature"
      " --plots=false";
  Result r = sirvio::test::runProgram("env", submit);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, "array 101\nmerge 102\n");
  // The array of two shards, then the merge after it.
  std::istringstream calls(readFile(path("sbatch.log")));
  std::string array, merge;
  std::getline(calls, array);
  std::getline(calls, merge);
  EXPECT_TRUE(contains(array, "--array=0-1")) << array;
  const std::string out = path("slurm").string();
  EXPECT_TRUE(contains(array, "--output=" + out + "/logs/shard-%A_%a.out")) << array;
  EXPECT_TRUE(contains(array, "montecarlo.sbatch shard " + out + " 2 ")) << array;
  EXPECT_TRUE(contains(merge, "--dependency=afterok:101")) << merge;
  EXPECT_TRUE(contains(merge, "montecarlo.sbatch merge " + out + " 2 --plots=false")) << merge;
  const fs::path logs = path("slurm") / "logs";
  const std::string shard0 = readFile(logs / "shard-101_0.out");
  const std::string shard1 = readFile(logs / "shard-101_1.out");
  const std::string merged = readFile(logs / "merge-102.out");
  EXPECT_TRUE(contains(shard0, "shard 0: ")) << shard0;  // the task's times
  EXPECT_TRUE(contains(shard1, "run 1/1")) << shard1;
  EXPECT_TRUE(contains(merged, "merged 2 shards")) << merged;
  EXPECT_TRUE(fs::exists(path("slurm") / "shard-0" / "runs" / "0" / "run.csv"));
  EXPECT_TRUE(fs::exists(path("slurm") / "shard-1" / "runs" / "1" / "run.csv"));
  expectSameNumbers(path("slurm") / "merged", path("full"));
  // A merged Monte Carlo is not submitted again.
  r = sirvio::test::runProgram("env", submit);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "merged exists")) << r.out;
}

TEST_F(SirvioMcTest, AnExistingOutDirIsResumedOrRefusedNeverOverwritten) {
  ASSERT_EQ(runMc(mc("out")).code, 0);
  const std::string kept = readFile(path("out") / "runs" / "0" / "ekf_none" / "estimate.csv");
  std::ofstream(path("out") / "runs" / "0" / "mark") << "a recomputed run would lose this\n";
  // The same Monte Carlo again: nothing to do, the finished runs are kept.
  Result r = runMc(mc("out"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "0 runs done, 2 already finished")) << r.out;
  EXPECT_TRUE(fs::exists(path("out") / "runs" / "0" / "mark"));
  // Another seed into the same folder is refused.
  r = runMc(mc("out", 6));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, (path("out") / "manifest.txt").string())) << r.out;
  EXPECT_TRUE(contains(r.out, "holds another Monte Carlo")) << r.out;
  EXPECT_EQ(readFile(path("out") / "runs" / "0" / "ekf_none" / "estimate.csv"), kept);
  // A folder that is no sirvio_mc output is refused and left as it is.
  fs::create_directories(path("other"));
  std::ofstream(path("other") / "precious.txt") << "precious\n";
  r = runMc(mc("other"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "holds no sirvio_mc manifest.txt; refusing to write into it"))
      << r.out;
  EXPECT_EQ(std::distance(fs::directory_iterator(path("other")), fs::directory_iterator()), 1);
}

TEST_F(SirvioMcTest, ShardsOfAnotherSeedDoNotMerge) {
  ASSERT_EQ(runMc(mc("seed5") + " --shard 0/2").code, 0);
  ASSERT_EQ(runMc(mc("seed6", 6) + " --shard 1/2").code, 0);
  const Result r = runMc("merge " + path("mixed").string() + " " + path("seed5").string() + " " +
                         path("seed6").string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, path("seed6").string() + ": was made with another config or seed"))
      << r.out;
  EXPECT_FALSE(fs::exists(path("mixed")));
}

TEST_F(SirvioMcTest, BadInputIsAClearErrorAndWritesNothing) {
  Result r = runMc("--config " + path("nope.yaml").string() +
                   " --runs 2 --mode features --out " + path("bad").string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, path("nope.yaml").string() + ": config file not found")) << r.out;
  r = runMc(mc("bad") + " --shard 3/2");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "--shard: expected i/n with 0 <= i < n (e.g. 0/4), got '3/2'"))
      << r.out;
  r = runMc(mc("bad") + " --estimators ekf_none,ekf_lidar");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "unknown estimator 'ekf_lidar' (known: ekf_none")) << r.out;
  r = runMc("merge " + path("bad").string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "usage: sirvio_mc merge OUT DIR...")) << r.out;
  EXPECT_FALSE(fs::exists(path("bad")));
}

}  // namespace

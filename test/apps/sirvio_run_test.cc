// sirvio_run end to end on a short feature-level dataset written by the simulator: both
// back-ends write every result file, and bad input gets a clear error and loses nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "sim/dataset_generator.h"
#include "sim/simulation.h"
#include "test/support/run_program.h"

namespace {

namespace fs = std::filesystem;

using Result = sirvio::test::ProgramResult;

Result runProgram(const std::string& args) {
  return sirvio::test::runProgram(SIRVIO_RUN_BINARY, args);
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

size_t lines(const fs::path& p) {
  std::ifstream in(p);
  size_t n = 0;
  std::string line;
  while (std::getline(in, line)) ++n;
  return n;
}

// One feature-level dataset for the whole suite (8 s of the MAHD descent from 3000 m).
class SirvioRunTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() /
                         ("sirvio_run_test_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    sirvio::sim::SimOptions o;
    o.mode = "features";
    o.duration = 8.0;
    o.trajectory.type = "mahd_descent";
    o.trajectory.start_altitude = 3000.0;
    o.terrain.type = "flat";
    sirvio::sim::SimulationStream stream(o, sirvio::SensorOptions{}, 11);
    sirvio::sim::generateDataset(stream, 11, (*root_ / "seq").string(), false);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  static std::string config() { return std::string(SIRVIO_SOURCE_DIR) + "/config/mahd.yaml"; }
  static std::string dataset() { return (*root_ / "seq").string(); }
  static fs::path* root_;
};
fs::path* SirvioRunTest::root_ = nullptr;

TEST_F(SirvioRunTest, BothBackendsWriteEveryFile) {
  const fs::path out = *root_ / "both";
  const Result r = runProgram("--dataset " + dataset() + " --config " + config() +
                              " --backend ekf,sliding --lrf-mode range_feature --init truth"
                              " --seed 2 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("ekf_range_feature"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sliding_range_feature"), std::string::npos) << r.out;
  for (const char* name : {"ekf_range_feature", "sliding_range_feature"}) {
    const fs::path d = out / name;
    for (const char* file : {"estimate.csv", "trajectory.tum", "errors.csv", "diagnostics.csv",
                             "summary.json"})
      EXPECT_TRUE(fs::is_regular_file(d / file)) << d / file;
    std::ifstream errors(d / "errors.csv");
    std::string header;
    std::getline(errors, header);
    EXPECT_EQ(header, "t,ep_x,ep_y,ep_z,ev_x,ev_y,ev_z,eth_x,eth_y,eth_z,nees_p,nees_v,nees_th,status");
    // 81 frames in 8 s at 10 Hz: one diagnostics row each; one estimate row per accepted
    // frame (at most 81), the errors beside it.
    EXPECT_EQ(lines(d / "diagnostics.csv"), 82u) << name;
    EXPECT_GE(lines(d / "estimate.csv"), 60u) << name;
    EXPECT_EQ(lines(d / "errors.csv"), lines(d / "estimate.csv")) << name;
    EXPECT_EQ(lines(d / "trajectory.tum"), lines(d / "estimate.csv")) << name;
    const std::string summary = readFile(d / "summary.json");
    // The summary's errors are the rows of errors.csv, each estimate counted once.
    EXPECT_NE(summary.find("\"frames_with_truth\": " + std::to_string(lines(d / "errors.csv") - 1)),
              std::string::npos)
        << name << summary;
    for (const char* key : {"\"backend\"", "\"lrf_mode\": \"range_feature\"", "\"frames\": 81",
                            "\"rmse_velocity\"", "\"final_velocity_error\"",
                            "\"final_position_error\"", "\"mean_nees\"", "\"fraction_in_band\"",
                            "\"diverged\"", "\"divergence_reason\"", "\"frontend_ms\"",
                            "\"backend_ms\"", "\"frames_per_second\""})
      EXPECT_NE(summary.find(key), std::string::npos) << name << " lacks " << key;
  }
}

TEST_F(SirvioRunTest, MissingDatasetIsAClearErrorAndWritesNothing) {
  const fs::path out = *root_ / "missing";
  const Result r = runProgram("--dataset " + (*root_ / "nope").string() + " --config " +
                              config() + " --out " + out.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("nope: dataset folder not found"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(SirvioRunTest, DatasetWithoutGroundTruthIsAClearError) {
  const fs::path copy = *root_ / "no_truth";
  fs::copy(dataset(), copy, fs::copy_options::recursive);
  fs::remove_all(copy / "mav0" / "state_groundtruth_estimate0");
  const Result r = runProgram("--dataset " + copy.string() + " --config " + config() +
                              " --out " + (*root_ / "no_truth_out").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("has no ground truth"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(*root_ / "no_truth_out"));
}

TEST_F(SirvioRunTest, UnknownModeBackendAndBadSetAreClearErrors) {
  const std::string base = "--dataset " + dataset() + " --config " + config() + " --out " +
                           (*root_ / "bad").string();
  Result r = runProgram(base + " --lrf-mode range_features");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("--lrf_mode: unknown value 'range_features' (known: none, facet, "
                       "range_feature)"),
            std::string::npos)
      << r.out;
  r = runProgram(base + " --backend ekf,ukf");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("unknown value 'ukf'"), std::string::npos) << r.out;
  r = runProgram(base + " --set eval.divergence_final_velocity_error=-1");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("--set eval.divergence_final_velocity_error=-1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("must be > 0"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(*root_ / "bad"));
}

TEST_F(SirvioRunTest, ExistingOutputIsKeptWithoutOverwrite) {
  const fs::path out = *root_ / "kept";
  fs::create_directories(out / "ekf_range_feature");
  { std::ofstream(out / "ekf_range_feature" / "summary.json") << "precious\n"; }
  const Result r = runProgram("--dataset " + dataset() + " --config " + config() + " --out " +
                              out.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("exists; pass --overwrite"), std::string::npos) << r.out;
  EXPECT_EQ(readFile(out / "ekf_range_feature" / "summary.json"), "precious\n");
  EXPECT_EQ(std::distance(fs::recursive_directory_iterator(out), fs::recursive_directory_iterator()), 2);
}

TEST_F(SirvioRunTest, WithoutLrfItRunsVisualOnlyAndSaysSo) {
  const fs::path copy = *root_ / "no_lrf";
  fs::copy(dataset(), copy, fs::copy_options::recursive);
  fs::remove_all(copy / "mav0" / "lrf0");
  const fs::path out = *root_ / "no_lrf_out";
  const Result r = runProgram("--dataset " + copy.string() + " --config " + config() +
                              " --backend ekf --lrf-mode range_feature --init truth --out " +
                              out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("has no lrf0/"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_regular_file(out / "ekf_none" / "errors.csv"));
  EXPECT_FALSE(fs::exists(out / "ekf_range_feature"));
}

// A hostile CSV line is found when the dataset is opened: an error naming file and line,
// and no output folder.
TEST_F(SirvioRunTest, HostileCsvLineIsAnErrorBeforeAnyOutput) {
  const fs::path copy = *root_ / "nan_imu";
  fs::copy(dataset(), copy, fs::copy_options::recursive);
  const fs::path imu = copy / "mav0" / "imu0" / "data.csv";
  std::string text = readFile(imu);
  const size_t line3 = text.find('\n', text.find('\n', text.find('\n') + 1) + 1) + 1;
  const size_t stamp_end = text.find(',', line3);  // keep the stamp, spoil the gyro
  text.replace(stamp_end, text.find('\n', line3) - stamp_end, ",nan,0,0,0,0,3.7");
  { std::ofstream(imu) << text; }
  const fs::path out = *root_ / "nan_imu_out";
  const Result r = runProgram("--dataset " + copy.string() + " --config " + config() +
                              " --backend ekf --lrf-mode none --init truth --out " + out.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("imu0/data.csv:4"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'nan'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
}

// An image that cannot be read is only found when the stream reaches it: the run stops there
// with a clear error, keeps every file it wrote up to there (each frame's diagnostics row)
// and says in OUT/error.txt why it stopped.
TEST_F(SirvioRunTest, UnreadableImageStopsTheRunAndKeepsWhatItWrote) {
  const fs::path seq = *root_ / "images";
  sirvio::sim::SimOptions o;
  o.mode = "images";
  o.duration = 1.0;
  o.trajectory.type = "mahd_descent";
  o.trajectory.start_altitude = 3000.0;
  o.terrain.type = "flat";
  sirvio::SensorOptions sensors;
  sensors.camera.width = 160;
  sensors.camera.height = 120;
  sirvio::sim::SimulationStream stream(o, sensors, 11);
  sirvio::sim::generateDataset(stream, 11, seq.string(), false);
  // The sixth image of eleven (0.5 s): five frames reach the estimator before it.
  const fs::path sixth = seq / "mav0" / "cam0" / "data" / "500000000.png";
  ASSERT_TRUE(fs::is_regular_file(sixth));
  { std::ofstream(sixth) << "not a PNG"; }
  const fs::path out = *root_ / "images_out";
  const Result r = runProgram("--dataset " + seq.string() + " --config " + config() +
                              " --backend ekf --lrf-mode none --init truth --out " + out.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("stopped after 5 frames"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cam0/data.csv:7"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cannot read image"), std::string::npos) << r.out;
  EXPECT_NE(readFile(out / "error.txt").find("stopped after 5 frames"), std::string::npos);
  EXPECT_EQ(lines(out / "ekf_none" / "diagnostics.csv"), 6u);  // header and 5 frames
  EXPECT_TRUE(fs::is_regular_file(out / "ekf_none" / "estimate.csv"));
  // Run again into the same folder: refused without --overwrite, nothing touched.
  const std::string before = readFile(out / "ekf_none" / "diagnostics.csv");
  const Result again = runProgram("--dataset " + dataset() + " --config " + config() +
                                  " --backend ekf --lrf-mode none --out " + out.string());
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.out.find("exists; pass --overwrite"), std::string::npos) << again.out;
  EXPECT_EQ(readFile(out / "ekf_none" / "diagnostics.csv"), before);
}

TEST(SirvioRun, HelpShowsItsOwnFlagsAndAnExample) {
  const Result r = runProgram("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* needle : {"--dataset", "--lrf_mode", "--set section.key=value", "example:"})
    EXPECT_NE(r.out.find(needle), std::string::npos) << needle;
  EXPECT_EQ(r.out.find("--flagfile"), std::string::npos);  // no gflags internals
}

}  // namespace

#include "sim/dataset_generator.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>

#include "core/dataset.h"
#include "core/error.h"
#include "core/tracks_io.h"
#include "test/support/analytic_terrain.h"
#include "test/support/temp_dir.h"

namespace sirvio::sim {
namespace {

namespace fs = std::filesystem;
using testing::PlaneTerrain;

class DatasetGeneratorTest : public ::testing::Test {
 protected:

  static SimOptions options(const std::string& mode, double duration) {
    SimOptions o;
    o.mode = mode;
    o.duration = duration;
    o.trajectory.type = "mahd_descent";
    o.trajectory.start_altitude = 3000.0;
    o.features.num_features = 30;
    return o;
  }

  GenerateSummary generate(const SimOptions& o, uint64_t seed, const fs::path& out,
                           bool overwrite = false) {
    SimulationStream stream(o, SensorOptions{}, seed, std::make_shared<PlaneTerrain>(50.0));
    return generateDataset(stream, seed, out.string(), overwrite);
  }

  // Every file under dir, by relative path, with its bytes.
  static std::map<std::string, std::string> files(const fs::path& dir) {
    std::map<std::string, std::string> out;
    for (const auto& entry : fs::recursive_directory_iterator(dir)) {
      if (!entry.is_regular_file()) continue;
      std::ifstream in(entry.path(), std::ios::binary);
      std::ostringstream bytes;
      bytes << in.rdbuf();
      out[fs::relative(entry.path(), dir).string()] = bytes.str();
    }
    return out;
  }

  const test::TempDir tmp_;
  const fs::path root_ = tmp_.path();
};

TEST_F(DatasetGeneratorTest, FeatureModeWritesAReadableDatasetAndTracks) {
  const fs::path out = root_ / "seq";
  const GenerateSummary s = generate(options("features", 2.0), 7, out);
  EXPECT_EQ(s.imu, 401u);
  EXPECT_EQ(s.ranges, 21u);
  EXPECT_EQ(s.frames, 21u);
  EXPECT_EQ(s.range_features, 3u);  // at t = 0, 1 and 2 s
  EXPECT_TRUE(fs::exists(out / "sim.yaml"));

  DatasetReader reader(out.string());
  EXPECT_EQ(reader.imuCount(), 401u);
  EXPECT_EQ(reader.rangeCount(), 21u);
  EXPECT_EQ(reader.imageCount(), 0u);
  ASSERT_TRUE(reader.hasGroundTruth());
  EXPECT_EQ(reader.groundTruth().size(), 401u);
  EXPECT_NEAR(reader.groundTruth().front().v_WI.z(), -56.0, 1e-9);

  const auto tracks = readFrameTracks((out / kTracksPath).string());
  ASSERT_EQ(tracks.size(), 21u);
  for (const FrameTracks& f : tracks) {
    EXPECT_TRUE(f.range);
    EXPECT_GE(f.obs.size(), 27u);
  }

  // sim.yaml is a config that reproduces the run.
  const ConfigFile config = ConfigFile::load((out / "sim.yaml").string());
  SimOptions back;
  config.read("sim", back);
  EXPECT_EQ(back.mode, "features");
  EXPECT_EQ(back.trajectory.start_altitude, 3000.0);
}

TEST_F(DatasetGeneratorTest, SameSeedSameBytesOtherSeedDiffers) {
  const SimOptions o = options("features", 1.0);
  generate(o, 7, root_ / "a");
  generate(o, 7, root_ / "b");
  generate(o, 8, root_ / "c");
  const auto a = files(root_ / "a"), b = files(root_ / "b"), c = files(root_ / "c");
  ASSERT_GE(a.size(), 8u);
  EXPECT_EQ(a, b);
  for (const char* name : {"mav0/imu0/data.csv", "mav0/lrf0/data.csv",
                           "mav0/state_groundtruth_estimate0/data.csv", kTracksPath}) {
    ASSERT_TRUE(a.count(name)) << name;
    EXPECT_NE(a.at(name), c.at(name)) << name;
  }
}

TEST_F(DatasetGeneratorTest, SimYamlReproducesTheRun) {
  SimOptions o = options("features", 1.0);
  o.trajectory.yaw_deg = 33.0;
  o.noise.initial_accel_bias = Eigen::Vector3d(0.01, -0.02, 0.005);
  generate(o, 11, root_ / "a");
  const ConfigFile config = ConfigFile::load((root_ / "a" / "sim.yaml").string());
  SensorOptions sensors;
  config.read("sensors", sensors);
  SimOptions back;
  config.read("sim", back);
  SimulationStream stream(back, sensors, 11, std::make_shared<PlaneTerrain>(50.0));
  generateDataset(stream, 11, (root_ / "b").string(), false);
  EXPECT_EQ(files(root_ / "a"), files(root_ / "b"));
}

TEST_F(DatasetGeneratorTest, ImagesModeIsByteIdenticalForOneSeed) {
  SimOptions o = options("images", 0.2);
  generate(o, 3, root_ / "a");
  generate(o, 3, root_ / "b");
  const auto a = files(root_ / "a"), b = files(root_ / "b");
  int pngs = 0;
  for (const auto& [name, bytes] : a) pngs += name.size() > 4 && name.substr(name.size() - 4) == ".png";
  EXPECT_EQ(pngs, 3);
  EXPECT_EQ(a, b);
  DatasetReader reader((root_ / "a").string());
  EXPECT_EQ(reader.imageCount(), 3u);
}

TEST_F(DatasetGeneratorTest, RefusesAnExistingFolderWithoutOverwrite) {
  const fs::path out = root_ / "seq";
  const SimOptions o = options("features", 0.5);
  generate(o, 1, out);
  EXPECT_THROW(generate(o, 1, out), Error);
  const auto before = files(out);
  EXPECT_NO_THROW(generate(o, 2, out, /*overwrite=*/true));
  EXPECT_NE(files(out), before);
}

}  // namespace
}  // namespace sirvio::sim

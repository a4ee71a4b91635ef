#include "sim/simulation_source.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/measurement_source.h"
#include "sim/dataset_generator.h"
#include "test/support/analytic_terrain.h"

namespace sirvio::sim {
namespace {

namespace fs = std::filesystem;

// One event reduced to what must agree between the stream and its dataset: kind, the bits
// of its time, and the value it carries.
struct Stamp {
  MeasurementEvent::Kind kind;
  uint64_t t_bits;
  double value;  // range, gyro x, or observation count
  bool operator==(const Stamp& o) const {
    return kind == o.kind && t_bits == o.t_bits && value == o.value;
  }
};

std::vector<Stamp> stamps(MeasurementSource& source) {
  std::vector<Stamp> out;
  MeasurementEvent e;
  while (source.next(&e)) {
    const double t = e.t();
    uint64_t bits;
    std::memcpy(&bits, &t, sizeof bits);
    double value = 0.0;
    switch (e.kind) {
      case MeasurementEvent::Kind::kImu: value = e.imu.gyro.x(); break;
      case MeasurementEvent::Kind::kRange: value = e.range.range; break;
      case MeasurementEvent::Kind::kImage: value = e.image.image.rows; break;
      case MeasurementEvent::Kind::kTracks: value = static_cast<double>(e.tracks.obs.size()); break;
    }
    out.push_back({e.kind, bits, value});
  }
  return out;
}

class SimulationSourceTest : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("sirvio_sim_source_" + std::to_string(::getpid()) +
                                         "_" + (std::string(GetParam())));
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

// Issue 14: the simulator's stream and the dataset written from it give bit-identical times
// for every IMU, LRF and image (or tracks) event. Rates whose ticks are not whole
// milliseconds (15 Hz camera, 30 Hz LRF) are where ns * 1e-9 and ns / 1e9 disagreed.
TEST_P(SimulationSourceTest, StreamAndItsDatasetGiveBitIdenticalEvents) {
  SimOptions o;
  o.mode = GetParam();
  o.duration = o.mode == "images" ? 0.7 : 2.0;
  o.trajectory.type = "mahd_descent";
  o.trajectory.start_altitude = 3000.0;
  o.features.num_features = 20;
  SensorOptions sensors;
  sensors.camera.rate_hz = 15.0;
  sensors.lrf.rate_hz = 30.0;
  if (o.mode == "images") {
    sensors.camera.width = 160;
    sensors.camera.height = 120;
  }
  const auto terrain = std::make_shared<testing::PlaneTerrain>(50.0);
  SimulationStream live(o, sensors, 5, terrain);
  SimulationSource live_source(live);
  const std::vector<Stamp> from_stream = stamps(live_source);

  SimulationStream written(o, sensors, 5, terrain);
  generateDataset(written, 5, root_.string(), false);
  DatasetSource dataset(root_.string(), sensors);
  EXPECT_EQ(dataset.yieldsTracks(), o.mode == "features");
  EXPECT_EQ(dataset.frameCount(), live.frameCount());
  const std::vector<Stamp> from_dataset = stamps(dataset);

  ASSERT_EQ(from_stream.size(), from_dataset.size());
  size_t imu = 0, ranges = 0, frames = 0;
  for (size_t i = 0; i < from_stream.size(); ++i) {
    ASSERT_TRUE(from_stream[i] == from_dataset[i]) << "event " << i;
    imu += from_stream[i].kind == MeasurementEvent::Kind::kImu;
    ranges += from_stream[i].kind == MeasurementEvent::Kind::kRange;
    frames += from_stream[i].kind == MeasurementEvent::Kind::kImage ||
              from_stream[i].kind == MeasurementEvent::Kind::kTracks;
  }
  EXPECT_EQ(imu, live.imuCount());
  EXPECT_GT(ranges, 2 * frames - 2);  // 30 Hz LRF beside the 15 Hz camera
  EXPECT_EQ(frames, live.frameCount());
}

INSTANTIATE_TEST_SUITE_P(Modes, SimulationSourceTest, ::testing::Values("images", "features"));

TEST(SimulationSource, ImuEventsCarryTheSimulatorsTruth) {
  SimOptions o;
  o.mode = "features";
  o.duration = 0.2;
  o.trajectory.type = "mahd_descent";
  o.trajectory.start_altitude = 3000.0;
  SimulationStream stream(o, SensorOptions{}, 3, std::make_shared<testing::PlaneTerrain>(50.0));
  SimulationSource source(stream);
  MeasurementEvent e;
  size_t imu = 0;
  while (source.next(&e)) {
    if (e.kind != MeasurementEvent::Kind::kImu) {
      EXPECT_FALSE(e.truth);
      continue;
    }
    ASSERT_TRUE(e.truth);
    EXPECT_EQ(e.truth->t, e.imu.t);
    EXPECT_NEAR(e.truth->v_WI.z(), -56.0, 1e-6);
    ++imu;
  }
  EXPECT_EQ(imu, 41u);
}

}  // namespace
}  // namespace sirvio::sim

#include "sim/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/so3.h"
#include "test/support/analytic_terrain.h"

namespace sirvio::sim {
namespace {

using testing::PlaneTerrain;

// A short fixed descent over flat ground at z = -200, in features mode.
SimOptions shortDescent(double duration) {
  SimOptions o;
  o.mode = "features";
  o.duration = duration;
  o.trajectory.type = "descent";
  o.trajectory.landing_xy = Eigen::Vector2d(100.0, -50.0);
  o.trajectory.horizontal_velocity = Eigen::Vector2d(12.0, -7.0);
  o.features.num_features = 40;
  return o;
}

std::shared_ptr<const Terrain> flat() { return std::make_shared<PlaneTerrain>(-200.0); }

int kindRank(SimEvent::Kind k) {
  return k == SimEvent::Kind::kImu ? 0 : (k == SimEvent::Kind::kRange ? 1 : 2);
}

TEST(SimulationStream, EventsComeInTimeOrderAtTheConfiguredRates) {
  SensorOptions sensors;
  SimulationStream stream(shortDescent(3.0), sensors, 7, flat());
  EXPECT_EQ(stream.imuCount(), 601u);
  EXPECT_EQ(stream.frameCount(), 31u);
  size_t imu = 0, ranges = 0, frames = 0;
  double last_t = -1.0;
  int last_rank = -1;
  std::optional<RangeSample> range_now;
  SimEvent e;
  while (stream.next(&e)) {
    double t = 0.0;
    switch (e.kind) {
      case SimEvent::Kind::kImu:
        t = e.imu.t;
        EXPECT_DOUBLE_EQ(e.truth.t, t);
        EXPECT_NEAR((e.truth.p_WI - stream.trajectory().position(t)).norm(), 0.0, 1e-9);
        EXPECT_DOUBLE_EQ(t, static_cast<double>(std::llround(imu * 5e6)) * 1e-9);
        ++imu;
        break;
      case SimEvent::Kind::kRange:
        t = e.range.t;
        range_now = e.range;
        ++ranges;
        break;
      case SimEvent::Kind::kTracks:
        t = e.tracks.t;
        EXPECT_EQ(e.frame_index, frames);
        ASSERT_TRUE(e.tracks.range);
        ASSERT_TRUE(range_now);
        EXPECT_EQ(e.tracks.range->t, t);
        EXPECT_EQ(e.tracks.range->range, range_now->range);
        EXPECT_FALSE(e.tracks.obs.empty());
        ++frames;
        break;
      case SimEvent::Kind::kImage:
        ADD_FAILURE() << "no images in features mode";
    }
    ASSERT_GE(t, last_t);
    if (t == last_t) {
      EXPECT_GT(kindRank(e.kind), last_rank);
    }
    last_t = t;
    last_rank = kindRank(e.kind);
  }
  EXPECT_EQ(imu, 601u);
  EXPECT_EQ(ranges, 31u);
  EXPECT_EQ(frames, 31u);
  EXPECT_DOUBLE_EQ(last_t, 3.0);
  EXPECT_DOUBLE_EQ(stream.progress(), 1.0);
}

TEST(SimulationStream, RangeFeaturesSitWhereTheBeamMeetsTheTerrain) {
  SensorOptions sensors;
  SimulationStream stream(shortDescent(3.0), sensors, 9, flat());
  const auto* features = stream.featureSimulator();
  ASSERT_NE(features, nullptr);
  int checked = 0;
  SimEvent e;
  while (stream.next(&e)) {
    if (e.kind != SimEvent::Kind::kTracks) continue;
    for (const Observation& obs : e.tracks.obs) {
      if (!obs.is_range_feature || obs.track_length != 1) continue;
      const Eigen::Isometry3d T_WC = stream.T_WC(e.tracks.t);
      const Eigen::Vector3d p_W = [&] {
        for (const auto& t : features->tracks())
          if (t.id == obs.track_id) return t.p_W;
        return Eigen::Vector3d(Eigen::Vector3d::Constant(NAN));
      }();
      // On the ground, on the optical axis (the aligned beam), at the LRF range within 5σ.
      EXPECT_NEAR(p_W.z(), -200.0, 1e-6);
      const Eigen::Vector3d p_C = T_WC.inverse() * p_W;
      EXPECT_NEAR(p_C.x(), 0.0, 1e-6);
      EXPECT_NEAR(p_C.y(), 0.0, 1e-6);
      EXPECT_NEAR(p_C.z(), obs.range, 5.0 * sensors.lrf.sigma);
      EXPECT_EQ(obs.range, e.tracks.range->range);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 3);  // t = 0, 1, 2 s; at 3 s three are still alive
}

TEST(SimulationStream, LrfRateIsIndependentOfTheCameraRate) {
  SensorOptions sensors;
  sensors.lrf.rate_hz = 4.0;
  SimulationStream stream(shortDescent(2.0), sensors, 7, flat());
  size_t ranges = 0, with_range = 0, frames = 0;
  SimEvent e;
  while (stream.next(&e)) {
    ranges += e.kind == SimEvent::Kind::kRange;
    if (e.kind == SimEvent::Kind::kTracks) {
      ++frames;
      if (e.tracks.range) {
        ++with_range;
        EXPECT_NEAR(std::fmod(e.tracks.t, 0.5), 0.0, 1e-9);  // 4 Hz and 10 Hz meet at 2 Hz
      }
    }
  }
  EXPECT_EQ(ranges, 9u);
  EXPECT_EQ(frames, 21u);
  EXPECT_EQ(with_range, 5u);
}

TEST(SimulationStream, LrfFollowsTheCameraRateByDefault) {
  // sensors.lrf.rate_hz = 0 (the default): one reading per image, at any camera rate.
  SensorOptions sensors;
  sensors.camera.rate_hz = 20.0;
  ASSERT_EQ(sensors.lrf.rate_hz, 0.0);
  SimulationStream stream(shortDescent(2.0), sensors, 7, flat());
  size_t ranges = 0, frames = 0, with_range = 0;
  SimEvent e;
  while (stream.next(&e)) {
    ranges += e.kind == SimEvent::Kind::kRange;
    if (e.kind == SimEvent::Kind::kTracks) {
      ++frames;
      with_range += e.tracks.range.has_value();
    }
  }
  EXPECT_EQ(frames, 41u);
  EXPECT_EQ(ranges, frames);
  EXPECT_EQ(with_range, frames);
}

TEST(SimulationStream, NoiseFreeImuReproducesTheGroundTruthOver200Seconds) {
  // The paper's horizontal scale test: 200 s at 50 m/s, 12 km above flat ground.
  SensorOptions sensors;
  sensors.camera.T_IC.linear() = so3::Exp(Eigen::Vector3d(0.02, -0.01, M_PI / 2));
  SimOptions o;
  o.mode = "features";
  o.trajectory.type = "horizontal";
  o.trajectory.start_xy = Eigen::Vector2d(-5000.0, 0.0);
  o.noise.imu = false;
  o.features.num_features = 0;
  o.features.range_feature_rate_hz = 0.0;
  SimulationStream stream(o, sensors, 3, flat());
  SimEvent e;
  bool first = true;
  Eigen::Matrix3d R;
  Eigen::Vector3d p, v;
  ImuSample prev;
  double worst = 0.0, end_t = 0.0;
  while (stream.next(&e)) {
    if (e.kind != SimEvent::Kind::kImu) continue;
    if (first) {
      R = e.truth.q_WI.toRotationMatrix();
      p = e.truth.p_WI;
      v = e.truth.v_WI;
      first = false;
    } else {
      const double dt = e.imu.t - prev.t;
      const Eigen::Vector3d a = R * prev.accel + sensors.gravity_W;
      p += v * dt + 0.5 * a * dt * dt;
      v += a * dt;
      R = R * so3::Exp(prev.gyro * dt);
      worst = std::max(worst, (p - e.truth.p_WI).norm());
    }
    prev = e.imu;
    end_t = e.imu.t;
  }
  EXPECT_DOUBLE_EQ(end_t, 200.0);
  EXPECT_LT(worst, 1e-3);
}

std::vector<SimEvent> run(SimulationStream& s) {
  std::vector<SimEvent> events;
  SimEvent e;
  while (s.next(&e)) events.push_back(e);
  return events;
}

TEST(SimulationStream, SameSeedSameEventsOtherSeedDiffers) {
  SensorOptions sensors;
  SimulationStream a(shortDescent(1.0), sensors, 5, flat()), b(shortDescent(1.0), sensors, 5, flat());
  SimulationStream c(shortDescent(1.0), sensors, 6, flat());
  const auto ea = run(a), eb = run(b), ec = run(c);
  ASSERT_EQ(ea.size(), eb.size());
  ASSERT_EQ(ea.size(), ec.size());
  bool differs = false;
  for (size_t i = 0; i < ea.size(); ++i) {
    ASSERT_EQ(ea[i].kind, eb[i].kind);
    if (ea[i].kind == SimEvent::Kind::kImu) {
      EXPECT_EQ(ea[i].imu.accel, eb[i].imu.accel);
      EXPECT_EQ(ea[i].imu.gyro, eb[i].imu.gyro);
      EXPECT_EQ(ea[i].truth.b_a, eb[i].truth.b_a);
      differs |= ea[i].imu.gyro != ec[i].imu.gyro;
    } else if (ea[i].kind == SimEvent::Kind::kRange) {
      EXPECT_EQ(ea[i].range.range, eb[i].range.range);
    } else if (ea[i].kind == SimEvent::Kind::kTracks) {
      ASSERT_EQ(ea[i].tracks.obs.size(), eb[i].tracks.obs.size());
      for (size_t j = 0; j < ea[i].tracks.obs.size(); ++j)
        EXPECT_EQ(ea[i].tracks.obs[j].uv, eb[i].tracks.obs[j].uv);
    }
  }
  EXPECT_TRUE(differs);
}

TEST(SimulationStream, RendersNoisyImagesInImagesMode) {
  SensorOptions sensors;
  SimOptions o = shortDescent(0.2);
  o.mode = "images";
  o.trajectory.start_altitude = 1500.0;
  SimulationStream a(o, sensors, 1, flat()), b(o, sensors, 1, flat()), c(o, sensors, 2, flat());
  std::vector<cv::Mat> ia, ib, ic;
  SimEvent e;
  while (a.next(&e))
    if (e.kind == SimEvent::Kind::kImage) ia.push_back(e.image.image);
  while (b.next(&e))
    if (e.kind == SimEvent::Kind::kImage) ib.push_back(e.image.image);
  while (c.next(&e))
    if (e.kind == SimEvent::Kind::kImage) ic.push_back(e.image.image);
  ASSERT_EQ(ia.size(), 3u);
  ASSERT_EQ(ic.size(), 3u);
  for (size_t i = 0; i < ia.size(); ++i) {
    ASSERT_EQ(ia[i].type(), CV_8UC1);
    ASSERT_EQ(ia[i].cols, 640);
    ASSERT_EQ(ia[i].rows, 480);
    cv::Scalar mean, sd;
    cv::meanStdDev(ia[i], mean, sd);
    EXPECT_GT(mean[0], 10.0);
    EXPECT_LT(mean[0], 245.0);
    EXPECT_EQ(cv::countNonZero(ia[i] != ib[i]), 0);
    // Another seed changes only the noise: the difference has std ≈ √2·σ (σ = 1 grey level).
    cv::Mat diff;
    ia[i].convertTo(diff, CV_64F);
    cv::Mat other;
    ic[i].convertTo(other, CV_64F);
    cv::meanStdDev(diff - other, mean, sd);
    EXPECT_NEAR(sd[0], std::sqrt(2.0), 0.1);
  }
}

TEST(SimOptions, ConfigFilesParseAndUnknownKeysAreRejected) {
  for (const char* name : {"/config/mahd.yaml", "/config/scale_test.yaml"}) {
    const ConfigFile f = ConfigFile::load(std::string(SIRVIO_SOURCE_DIR) + name);
    SimOptions o;
    EXPECT_NO_THROW(f.read("sim", o)) << name;
  }
  SimOptions o;
  const ConfigFile scale = ConfigFile::load(std::string(SIRVIO_SOURCE_DIR) + "/config/scale_test.yaml");
  scale.read("sim", o);
  EXPECT_EQ(o.trajectory.type, "horizontal");
  EXPECT_EQ(o.terrain.type, "flat");
  EXPECT_EQ(o.trajectory.velocity, Eigen::Vector3d(50, 0, 0));
  EXPECT_DOUBLE_EQ(o.trajectory.start_altitude, 12000.0);

  const ConfigFile bad = ConfigFile::fromString("sim:\n  trajectory:\n    start_altitud: 3\n");
  EXPECT_THROW(bad.read("sim", o), Error);
  const ConfigFile mode = ConfigFile::fromString("sim:\n  mode: video\n");
  EXPECT_THROW(mode.read("sim", o), Error);

  // The printed options read back to the same values.
  SimOptions p;
  p.trajectory.yaw_deg = 12.5;
  p.noise.image_sigma = 2.0;
  const ConfigFile round = ConfigFile::fromString(printConfig("sim", p));
  SimOptions q;
  round.read("sim", q);
  EXPECT_EQ(q.trajectory.yaw_deg, 12.5);
  EXPECT_EQ(q.noise.image_sigma, 2.0);
}

TEST(SimulationStream, NoRangeEventsWhileTheGroundIsBeyondTheLrf) {
  // Descending at 56 m/s from 14100 m, the ground comes within the LRF's 14000 m after
  // about 1.8 s; until then there is no reading at all, and no range feature.
  SensorOptions sensors;
  SimOptions o = shortDescent(4.0);
  o.trajectory.start_altitude = 14100.0;
  o.trajectory.require_lrf = false;
  SimulationStream stream(o, sensors, 4, flat());
  SimEvent e;
  double first_range_t = -1.0;
  int frames_without = 0;
  while (stream.next(&e)) {
    if (e.kind == SimEvent::Kind::kRange) {
      if (first_range_t < 0.0) first_range_t = e.range.t;
      EXPECT_LE(e.range.range, 14000.0 + 5.0);
    }
    if (e.kind == SimEvent::Kind::kTracks && !e.tracks.range) {
      ++frames_without;
      for (const Observation& obs : e.tracks.obs) EXPECT_FALSE(obs.is_range_feature);
    }
  }
  // In range from t = 100/56 s ≈ 1.79 s: the first reading is at 1.8 s.
  EXPECT_DOUBLE_EQ(first_range_t, 1.8);
  EXPECT_EQ(frames_without, 18);
}

TEST(SimulationStream, ImpossibleTrajectoryIsAnError) {
  SensorOptions sensors;
  SimOptions o = shortDescent(1.0);
  o.trajectory.type = "mahd_descent";
  o.trajectory.start_altitude = 20000.0;
  o.trajectory.max_attempts = 3;
  EXPECT_THROW(SimulationStream(o, sensors, 1, flat()), Error);
}

}  // namespace
}  // namespace sirvio::sim

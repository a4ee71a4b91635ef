#include "sim/sensors/feature_track_simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include "sim/sensors/lrf_model.h"
#include "sim/sensors/trajectory.h"
#include "test/support/analytic_terrain.h"

namespace sirvio::sim {
namespace {

using testing::PlaneTerrain;
using testing::StepTerrain;

const FeatureTrackSimulator::Track* findTrack(const FeatureTrackSimulator& sim, uint64_t id) {
  for (const auto& t : sim.tracks())
    if (t.id == id) return &t;
  return nullptr;
}

TEST(FeatureTrackSimulator, ObservationsAreTrueProjectionsPlusPixelNoise) {
  auto terrain = std::make_shared<PlaneTerrain>(0.0, 0.05, -0.02);
  SensorOptions sensors;
  FeatureTrackOptions o;
  o.max_range_features = 0;
  FeatureTrackSimulator sim(terrain, sensors, o, 11);
  LrfModel lrf(sensors.lrf, sensors.camera.T_IC, terrain, 3, true);
  const PinholeCamera camera = sensors.camera.camera();
  const ConstantVelocityTrajectory traj({0, 0, 2500}, {20, -10, -56},
                                        cameraDownAttitude(sensors.camera.T_IC, 0.2), 10.0);
  std::map<uint64_t, int> last_length;
  std::vector<double> err_u, err_v;
  int range_features = 0;
  for (int k = 0; k < 40; ++k) {
    const double t = 0.1 * k;
    const Eigen::Isometry3d T_WI = traj.T_WI(t);
    const Eigen::Isometry3d T_CW = (T_WI * sensors.camera.T_IC).inverse();
    const auto range = lrf.measure(t, T_WI);
    ASSERT_TRUE(range);
    const FrameTracks f = sim.step(t, T_WI, range);
    EXPECT_DOUBLE_EQ(f.t, t);
    ASSERT_TRUE(f.range);
    EXPECT_EQ(f.range->range, range->range);
    int ordinary = 0;
    std::set<uint64_t> ids;
    std::map<uint64_t, int> lengths;
    for (const Observation& obs : f.obs) {
      EXPECT_TRUE(ids.insert(obs.track_id).second) << "duplicate track id in one frame";
      const auto* track = findTrack(sim, obs.track_id);
      ASSERT_NE(track, nullptr);
      const Eigen::Vector3d p_C = T_CW * track->p_W;
      ASSERT_GT(p_C.z(), 0.0);
      EXPECT_NEAR(track->p_W.z(), terrain->height(track->p_W.x(), track->p_W.y()), 1e-6);
      Eigen::Vector2d uv_true;
      ASSERT_TRUE(camera.project(p_C, &uv_true));
      const Eigen::Vector2d uv = camera.normalizedToPixel(obs.uv);
      EXPECT_LT((uv - uv_true).norm(), 6.0);
      err_u.push_back(uv.x() - uv_true.x());
      err_v.push_back(uv.y() - uv_true.y());
      const auto it = last_length.find(obs.track_id);
      EXPECT_EQ(obs.track_length, it == last_length.end() ? 1 : it->second + 1);
      lengths[obs.track_id] = obs.track_length;
      if (obs.is_range_feature) {
        EXPECT_GT(obs.range, 0.0);
        if (obs.track_length == 1) {
          ++range_features;
          EXPECT_EQ(obs.range, range->range);
          EXPECT_LT((uv - Eigen::Vector2d(camera.cx(), camera.cy())).norm(), 6.0);
        }
      } else {
        EXPECT_EQ(obs.range, 0.0);
        ++ordinary;
      }
    }
    last_length = lengths;
    EXPECT_GE(ordinary, o.num_features * 9 / 10) << "frame " << k;
    EXPECT_LE(ordinary, o.num_features);
  }
  EXPECT_EQ(range_features, 4);  // 1 Hz over 4 s
  const auto sd = [](const std::vector<double>& e) {
    double s2 = 0;
    for (double x : e) s2 += x * x;
    return std::sqrt(s2 / e.size());
  };
  ASSERT_GT(err_u.size(), 4000u);
  EXPECT_NEAR(sd(err_u), 1.0, 0.05);
  EXPECT_NEAR(sd(err_v), 1.0, 0.05);
}

TEST(FeatureTrackSimulator, TracksSurviveWhileVisibleAndIdsAreNeverReused) {
  auto terrain = std::make_shared<PlaneTerrain>(0.0);
  SensorOptions sensors;
  FeatureTrackOptions o;
  o.range_feature_rate_hz = 0.0;
  FeatureTrackSimulator sim(terrain, sensors, o, 5, false);
  const ConstantVelocityTrajectory traj({0, 0, 3000}, {40, 0, -56},
                                        cameraDownAttitude(sensors.camera.T_IC, 0.0), 10.0);
  std::set<uint64_t> seen, alive;
  int long_tracks = 0;
  for (int k = 0; k < 50; ++k) {
    const FrameTracks f = sim.step(0.1 * k, traj.T_WI(0.1 * k), std::nullopt);
    EXPECT_FALSE(f.range);
    std::set<uint64_t> now;
    for (const Observation& obs : f.obs) {
      EXPECT_FALSE(obs.is_range_feature);
      if (!alive.count(obs.track_id)) {
        EXPECT_TRUE(seen.insert(obs.track_id).second);
      }
      now.insert(obs.track_id);
      long_tracks += obs.track_length == 50;
    }
    alive = now;
  }
  // Slow image motion at 3 km: most features of the first frame stay in view for 5 s.
  EXPECT_GT(long_tracks, 30);
}

TEST(FeatureTrackSimulator, NeverObservesPointsHiddenBehindACanyonWall) {
  // Plateau at z = 0 for x >= 0, floor 3 km below for x < 0; the camera flies over the
  // plateau away from the edge, so floor points near the wall's base disappear behind it.
  auto terrain = std::make_shared<StepTerrain>(0.0, -3000.0, 0.0);
  SensorOptions sensors;
  FeatureTrackOptions o;
  o.range_feature_rate_hz = 0.0;
  FeatureTrackSimulator sim(terrain, sensors, o, 21, false);
  const ConstantVelocityTrajectory traj({1500, 0, 2000}, {200, 0, 0},
                                        cameraDownAttitude(sensors.camera.T_IC, 0.0), 10.0);
  const PinholeCamera camera = sensors.camera.camera();
  std::map<uint64_t, Eigen::Vector3d> previous;
  int floor_observations = 0, occlusion_losses = 0;
  for (int k = 0; k < 50; ++k) {
    const Eigen::Isometry3d T_WC = traj.T_WI(0.1 * k) * sensors.camera.T_IC;
    const FrameTracks f = sim.step(0.1 * k, traj.T_WI(0.1 * k), std::nullopt);
    std::map<uint64_t, Eigen::Vector3d> current;
    for (const Observation& obs : f.obs) {
      const Eigen::Vector3d p = findTrack(sim, obs.track_id)->p_W;
      current[obs.track_id] = p;
      floor_observations += p.z() < -2999.0;
      // Independent check: the sight line stays above the ground all the way to the point.
      const Eigen::Vector3d c = T_WC.translation();
      for (int i = 1; i < 400; ++i) {
        const Eigen::Vector3d q = c + (p - c) * (i / 400.0);
        ASSERT_GT(q.z(), terrain->height(q.x(), q.y()) - 1e-6) << "hidden point observed";
      }
    }
    // A track that vanished although its point is in front and inside the image was occluded.
    for (const auto& [id, p] : previous) {
      if (current.count(id)) continue;
      Eigen::Vector2d uv;
      const Eigen::Vector3d p_C = T_WC.inverse() * p;
      if (p_C.z() > 0 && camera.project(p_C, &uv) && camera.isInImage(uv, o.border))
        ++occlusion_losses;
    }
    previous = current;
  }
  EXPECT_GT(floor_observations, 100);
  EXPECT_GT(occlusion_losses, 10);
}

TEST(FeatureTrackSimulator, RangeFeaturesAliveAtOnceAreCapped) {
  auto terrain = std::make_shared<PlaneTerrain>(0.0);
  SensorOptions sensors;
  FeatureTrackOptions o;
  o.range_feature_rate_hz = 5.0;
  o.max_range_features = 2;
  FeatureTrackSimulator sim(terrain, sensors, o, 8);
  const ConstantVelocityTrajectory traj({0, 0, 3000}, {10, 0, -56},
                                        cameraDownAttitude(sensors.camera.T_IC, 0.0), 10.0);
  int created = 0;
  for (int k = 0; k < 30; ++k) {
    const FrameTracks f = sim.step(0.1 * k, traj.T_WI(0.1 * k), RangeSample{0.1 * k, 3000.0});
    int alive = 0;
    for (const Observation& obs : f.obs) {
      alive += obs.is_range_feature;
      created += obs.is_range_feature && obs.track_length == 1;
    }
    EXPECT_LE(alive, 2);
  }
  EXPECT_EQ(created, 2);  // both stay in view near the image centre for the 3 s
}

TEST(FeatureTrackSimulator, SameSeedSameTracks) {
  auto terrain = std::make_shared<PlaneTerrain>(0.0);
  SensorOptions sensors;
  FeatureTrackOptions o;
  FeatureTrackSimulator a(terrain, sensors, o, 3), b(terrain, sensors, o, 3), c(terrain, sensors, o, 4);
  const ConstantVelocityTrajectory traj({0, 0, 1000}, {0, 0, -56},
                                        cameraDownAttitude(sensors.camera.T_IC, 0.0), 1.0);
  const RangeSample r{0.0, 1000.0};
  const FrameTracks fa = a.step(0, traj.T_WI(0), r), fb = b.step(0, traj.T_WI(0), r);
  const FrameTracks fc = c.step(0, traj.T_WI(0), r);
  ASSERT_EQ(fa.obs.size(), fb.obs.size());
  for (size_t i = 0; i < fa.obs.size(); ++i) EXPECT_EQ(fa.obs[i].uv, fb.obs[i].uv);
  ASSERT_FALSE(fc.obs.empty());
  EXPECT_NE(fa.obs.back().uv, fc.obs.back().uv);
}

}  // namespace
}  // namespace sirvio::sim

#include "sim/sensors/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/so3.h"
#include "sim/terrain/terrain_factory.h"
#include "test/support/analytic_terrain.h"

namespace sirvio::sim {
namespace {

using testing::PlaneTerrain;
using testing::StepTerrain;

SensorOptions defaultSensors() { return SensorOptions{}; }

TEST(CameraDownAttitude, CameraZPointsDownForAnyExtrinsics) {
  Eigen::Isometry3d T_IC = Eigen::Isometry3d::Identity();
  for (const Eigen::Vector3d& phi : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.3, -0.2, 1.1),
                                     Eigen::Vector3d(M_PI / 2, 0, 0)}) {
    T_IC.linear() = so3::Exp(phi);
    for (double yaw : {0.0, 0.7, -2.0}) {
      const Eigen::Matrix3d R_WC = cameraDownAttitude(T_IC, yaw).toRotationMatrix() * T_IC.linear();
      EXPECT_NEAR((R_WC.col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
      EXPECT_NEAR((R_WC.col(0) - Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0)).norm(), 0.0,
                  1e-12);
      EXPECT_NEAR(R_WC.determinant(), 1.0, 1e-12);
    }
  }
}

TEST(ConstantVelocityTrajectory, MovesStraightAtConstantAttitude) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()));
  const ConstantVelocityTrajectory traj({1, 2, 3}, {4, -5, -56}, q, 10.0);
  const NavState s = traj.state(2.5);
  EXPECT_DOUBLE_EQ(s.t, 2.5);
  EXPECT_NEAR((s.p_WI - Eigen::Vector3d(11, -10.5, -137)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.v_WI - Eigen::Vector3d(4, -5, -56)).norm(), 0.0, 0.0);
  EXPECT_NEAR(s.q_WI.angularDistance(q), 0.0, 1e-12);
  EXPECT_NEAR((traj.T_WI(2.5).translation() - s.p_WI).norm(), 0.0, 1e-12);
}

TEST(MahdSampler, DescentsOverFlatTerrainMeetEveryConstraint) {
  const PlaneTerrain terrain(-1500.0);
  const SensorOptions sensors = defaultSensors();
  TrajectoryOptions o;
  std::vector<double> vx, vy;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    const TrajectorySample s = makeTrajectory(o, terrain, sensors, seed);
    const ConstantVelocityTrajectory& t = s.trajectory;
    EXPECT_TRUE(trajectoryViolation(t, terrain, sensors, o).empty());
    EXPECT_DOUBLE_EQ(t.velocity().z(), -56.0);
    EXPECT_NEAR(t.duration(), 11800.0 / 56.0, 1e-9);
    EXPECT_NEAR(s.landing_point_W.z(), -1500.0, 1e-9);
    const Eigen::Vector3d p_end = t.position(t.duration());
    EXPECT_NEAR(p_end.z() - terrain.height(p_end.x(), p_end.y()), 200.0, 1e-6);
    EXPECT_NEAR((p_end.head<2>() - s.landing_point_W.head<2>()).norm(), 0.0, 1e-6);
    EXPECT_NEAR(t.position(0.0).z() - s.landing_point_W.z(), 12000.0, 1e-6);
    vx.push_back(t.velocity().x());
    vy.push_back(t.velocity().y());
  }
  // v_x, v_y ~ N(0, 15²): sample std of 300 draws is within 15% of 15 with high probability.
  for (const auto* v : {&vx, &vy}) {
    double sum = 0, sum2 = 0;
    for (double x : *v) sum += x, sum2 += x * x;
    const double mean = sum / v->size();
    const double sd = std::sqrt(sum2 / v->size() - mean * mean);
    EXPECT_NEAR(mean, 0.0, 3.0);
    EXPECT_NEAR(sd, 15.0, 2.25);
  }
}

TEST(MahdSampler, SameSeedSameTrajectoryOtherSeedDiffers) {
  const PlaneTerrain terrain(0.0);
  const SensorOptions sensors;
  const TrajectoryOptions o;
  const auto a = makeTrajectory(o, terrain, sensors, 7).trajectory;
  const auto b = makeTrajectory(o, terrain, sensors, 7).trajectory;
  const auto c = makeTrajectory(o, terrain, sensors, 8).trajectory;
  EXPECT_EQ(a.position(0.0), b.position(0.0));
  EXPECT_EQ(a.velocity(), b.velocity());
  EXPECT_NE(a.position(0.0), c.position(0.0));
  EXPECT_NE(a.velocity(), c.velocity());
}

TEST(MahdSampler, ResamplesUntilTheLrfStaysInRangeOverSteepTerrain) {
  // A 30° slope: some descents start more than 14 km above the ground under the beam.
  const PlaneTerrain terrain(0.0, std::tan(30.0 * M_PI / 180.0), 0.0, 60000.0);
  const SensorOptions sensors;
  TrajectoryOptions o;
  o.horizontal_velocity_sigma = 40.0;
  int resampled = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    const TrajectorySample s = makeTrajectory(o, terrain, sensors, seed);
    resampled += s.attempts > 1;
    const auto& t = s.trajectory;
    EXPECT_TRUE(trajectoryViolation(t, terrain, sensors, o).empty());
    for (double time = 0.0; time <= t.duration(); time += 5.0) {
      const Eigen::Vector3d p = t.position(time);
      const auto hit = terrain.intersect(p, Eigen::Vector3d(0, 0, -1), 1e6);
      ASSERT_TRUE(hit);
      EXPECT_LE(hit->distance, sensors.lrf.max_range);
      EXPECT_GE(hit->distance, sensors.lrf.min_range);
    }
  }
  EXPECT_GT(resampled, 0);
}

TEST(MahdSampler, RejectsPathsThroughACanyonWall) {
  // Landing on the floor 5 km below a plateau; drifting from over the plateau would cross
  // the wall's top, so such descents must be refused.
  const StepTerrain terrain(0.0, -5000.0, 0.0);
  const SensorOptions sensors;
  TrajectoryOptions o;
  o.type = "descent";
  o.landing_xy = Eigen::Vector2d(-100.0, 0.0);
  o.horizontal_velocity = Eigen::Vector2d(-30.0, 0.0);  // started over x > 0, the plateau
  o.require_lrf = false;
  try {
    makeTrajectory(o, terrain, sensors, 1);
    FAIL() << "a path through the wall was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("runs into the terrain"), std::string::npos) << e.what();
  }
  o.horizontal_velocity = Eigen::Vector2d(30.0, 0.0);  // comes from over the floor
  EXPECT_NO_THROW(makeTrajectory(o, terrain, sensors, 1));
}

TEST(MahdSampler, ImpossibleConstraintsGiveAClearError) {
  const PlaneTerrain terrain(0.0);
  const SensorOptions sensors;
  TrajectoryOptions o;
  o.start_altitude = 15000.0;  // above the LRF's 14 km at the start of every descent
  o.max_attempts = 20;
  try {
    makeTrajectory(o, terrain, sensors, 3);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("20 attempts"), std::string::npos) << what;
    EXPECT_NE(what.find("max_range"), std::string::npos) << what;
  }
  o.require_lrf = false;
  EXPECT_NO_THROW(makeTrajectory(o, terrain, sensors, 3));

  TrajectoryOptions zero;
  zero.max_attempts = 0;
  EXPECT_THROW(makeTrajectory(zero, terrain, sensors, 3), Error);

  TrajectoryOptions margin;
  margin.landing_margin = 60000.0;  // wider than half the terrain
  EXPECT_THROW(makeTrajectory(margin, terrain, sensors, 3), Error);

  // A terrain 10 km wide cannot fill a 90° view from 12 km.
  const PlaneTerrain small(0.0, 0.0, 0.0, 10000.0);
  TrajectoryOptions fov;
  fov.landing_margin = 0.0;
  fov.horizontal_velocity_sigma = 0.0;
  fov.max_attempts = 5;
  try {
    makeTrajectory(fov, small, sensors, 3);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("field of view"), std::string::npos) << e.what();
  }

  TrajectoryOptions upward;
  upward.vertical_velocity = 10.0;
  EXPECT_THROW(makeTrajectory(upward, terrain, sensors, 3), Error);
}

TEST(MahdSampler, ConfigRejectsZeroAttempts) {
  const ConfigFile f = ConfigFile::fromString("sim:\n  max_attempts: 0\n");
  TrajectoryOptions o;
  EXPECT_THROW(f.read("sim", o), Error);
}

TEST(HorizontalTrajectory, LevelFlightTwelveKilometresAboveFlatGround) {
  const PlaneTerrain terrain(-300.0);
  const SensorOptions sensors;
  TrajectoryOptions o;
  o.type = "horizontal";
  o.start_xy = Eigen::Vector2d(-5000.0, 0.0);
  const TrajectorySample s = makeTrajectory(o, terrain, sensors, 0);
  const auto& t = s.trajectory;
  EXPECT_EQ(t.velocity(), Eigen::Vector3d(50.0, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(t.duration(), 200.0);
  for (double time : {0.0, 100.0, 200.0})
    EXPECT_NEAR(t.position(time).z() - terrain.height(0, 0), 12000.0, 1e-9);
  const Eigen::Matrix3d R_WC = t.orientation() * sensors.camera.T_IC.linear();
  EXPECT_NEAR((R_WC.col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace sirvio::sim

namespace sirvio::sim {
namespace {

// The procedural canyon (relief of several km, steep walls): every sampled descent keeps
// the terrain in the whole view and the LRF in range, checked here at other times and with
// more rays than the sampler uses.
TEST(MahdSampler, CanyonDescentsMeetTheConstraintsForManySeeds) {
  TerrainOptions t;
  t.grid_spacing_m = 160.0;  // coarse posts build fast; the relief stays the canyon's
  const auto terrain = makeTerrain(t);
  const SensorOptions sensors;
  const PinholeCamera camera = sensors.camera.camera();
  const TrajectoryOptions o;
  int resampled = 0;
  for (uint64_t seed = 100; seed < 110; ++seed) {
    const TrajectorySample s = makeTrajectory(o, *terrain, sensors, seed);
    resampled += s.attempts > 1;
    const auto& traj = s.trajectory;
    EXPECT_NEAR(s.landing_point_W.z(),
                terrain->height(s.landing_point_W.x(), s.landing_point_W.y()), 1e-9);
    const Eigen::Vector3d end = traj.position(traj.duration());
    EXPECT_NEAR(end.z() - s.landing_point_W.z(), 200.0, 1e-6);
    EXPECT_NEAR(traj.position(0).z() - s.landing_point_W.z(), 12000.0, 1e-6);
    for (double time = 0.37; time < traj.duration(); time += 7.3) {
      const Eigen::Isometry3d T_WC = traj.T_WI(time) * sensors.camera.T_IC;
      for (int i = 0; i <= 8; ++i) {
        for (int j = 0; j <= 6; ++j) {
          const Eigen::Vector2d px(i * (camera.width() - 1) / 8.0, j * (camera.height() - 1) / 6.0);
          const Eigen::Vector3d d = (T_WC.linear() * camera.unproject(px)).normalized();
          const auto hit = terrain->intersect(T_WC.translation(), d, 1e6);
          ASSERT_TRUE(hit) << "seed " << seed << " t " << time;
          EXPECT_TRUE(terrain->bounds().contains(hit->point.head<2>()));
        }
      }
      const auto beam = terrain->intersect(T_WC.translation(), T_WC.linear().col(2), 1e6);
      ASSERT_TRUE(beam);
      EXPECT_LE(beam->distance, sensors.lrf.max_range);
      EXPECT_GE(beam->distance, sensors.lrf.min_range);
    }
  }
  RecordProperty("resampled_descents", resampled);
}

}  // namespace
}  // namespace sirvio::sim

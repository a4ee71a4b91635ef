#include "core/ground_truth.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/time.h"

namespace sirvio {
namespace {

NavState sample(double t, double yaw, const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  NavState s;
  s.t = t;
  s.q_WI = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  s.p_WI = p;
  s.v_WI = v;
  s.b_g = Eigen::Vector3d(0.0, 0.0, t);
  return s;
}

GroundTruth twoSamples() {
  return GroundTruth({sample(1.0, 0.0, {0, 0, 100}, {1, 0, -56}),
                      sample(1.005, 0.2, {1, 2, 99}, {3, 0, -58})},
                     "test");
}

TEST(GroundTruth, InterpolatesPositionVelocityBiasLinearlyAndAttitudeBySlerp) {
  const GroundTruth truth = twoSamples();
  // 1.00125 s is a quarter of the way (whole nanoseconds: 1250000 of 5000000).
  const NavState s = truth.at(1.00125);
  EXPECT_NEAR(s.p_WI.x(), 0.25, 1e-12);
  EXPECT_NEAR(s.p_WI.y(), 0.5, 1e-12);
  EXPECT_NEAR(s.p_WI.z(), 99.75, 1e-12);
  EXPECT_NEAR(s.v_WI.x(), 1.5, 1e-12);
  EXPECT_NEAR(s.v_WI.z(), -56.5, 1e-12);
  EXPECT_NEAR(s.b_g.z(), 1.00125, 1e-12);
  const Eigen::AngleAxisd aa(s.q_WI);
  EXPECT_NEAR(aa.angle(), 0.05, 1e-12);
  EXPECT_NEAR(std::abs(aa.axis().z()), 1.0, 1e-12);
  EXPECT_EQ(s.t, 1.00125);
}

TEST(GroundTruth, ReturnsASampleExactlyAtItsOwnTime) {
  const GroundTruth truth = twoSamples();
  const NavState s = truth.at(1.005);
  EXPECT_EQ(s.p_WI, Eigen::Vector3d(1, 2, 99));
  EXPECT_EQ(s.q_WI.coeffs(), truth.states()[1].q_WI.coeffs());
  const Eigen::Isometry3d T = truth.pose(1.0);
  EXPECT_EQ(T.translation(), Eigen::Vector3d(0, 0, 100));
  EXPECT_TRUE(T.linear().isIdentity(0.0));
}

TEST(GroundTruth, RefusesTimesOutsideItsSamplesAndUnorderedInput) {
  const GroundTruth truth = twoSamples();
  EXPECT_TRUE(truth.covers(1.0));
  EXPECT_TRUE(truth.covers(1.005));
  EXPECT_FALSE(truth.covers(toSeconds(999999999)));
  EXPECT_FALSE(truth.covers(toSeconds(1005000001)));
  EXPECT_THROW(truth.at(0.5), Error);
  EXPECT_THROW(truth.at(2.0), Error);
  EXPECT_THROW(GroundTruth(std::vector<NavState>(), "empty").at(0.0), Error);
  const NavState s = sample(1.0, 0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_THROW(GroundTruth({s, s}, "dup"), Error);
}

}  // namespace
}  // namespace sirvio

#include "sim/sensors/lrf_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "core/so3.h"
#include "sim/sensors/trajectory.h"
#include "test/support/analytic_terrain.h"

namespace sirvio::sim {
namespace {

using testing::PlaneTerrain;
using testing::StepTerrain;

Eigen::Isometry3d downPose(const Eigen::Vector3d& p_WI, const Eigen::Isometry3d& T_IC) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = cameraDownAttitude(T_IC, 0.0).toRotationMatrix();
  T.translation() = p_WI;
  return T;
}

TEST(LrfModel, FlatTerrainRangeIsTheHeightAboveGround) {
  auto terrain = std::make_shared<PlaneTerrain>(250.0);
  LrfOptions o;
  const Eigen::Isometry3d T_IC = Eigen::Isometry3d::Identity();
  LrfModel lrf(o, T_IC, terrain, 1, /*noise=*/false);
  for (double h : {11.0, 200.0, 5000.0, 12000.0, 13999.0}) {
    const auto r = lrf.measure(1.5, downPose({30, -40, 250.0 + h}, T_IC));
    ASSERT_TRUE(r) << h;
    EXPECT_NEAR(r->range, h, 1e-9);
    EXPECT_DOUBLE_EQ(r->t, 1.5);
  }
}

TEST(LrfModel, OffAxisBeamThroughTclOnATiltedPlane) {
  // Plane z = gx·x + gy·y; the beam leaves the camera at T_CL (tilted by 15°, offset 5 cm).
  const double gx = std::tan(25.0 * M_PI / 180.0), gy = -0.1;
  auto terrain = std::make_shared<PlaneTerrain>(100.0, gx, gy);
  LrfOptions o;
  o.T_CL.linear() = so3::Exp(Eigen::Vector3d(0.0, 15.0 * M_PI / 180.0, 0.0));
  o.T_CL.translation() = Eigen::Vector3d(0.05, 0.0, 0.0);
  Eigen::Isometry3d T_IC = Eigen::Isometry3d::Identity();
  T_IC.linear() = so3::Exp(Eigen::Vector3d(0.2, -0.1, 0.3));
  T_IC.translation() = Eigen::Vector3d(0.1, 0.2, -0.05);
  LrfModel lrf(o, T_IC, terrain, 1, false);
  const Eigen::Isometry3d T_WI = downPose({500, 800, 3000}, T_IC);
  const Eigen::Isometry3d T_WL = T_WI * T_IC * o.T_CL;
  const Eigen::Vector3d p = T_WL.translation(), d = T_WL.linear().col(2);
  // Analytic: p + s·d on z = 100 + gx·x + gy·y.
  const double s = (100.0 + gx * p.x() + gy * p.y() - p.z()) / (d.z() - gx * d.x() - gy * d.y());
  const auto r = lrf.trueRange(T_WI);
  ASSERT_TRUE(r);
  EXPECT_NEAR(*r, s, 1e-9);
  EXPECT_GT(std::abs(*r - (p.z() - terrain->height(p.x(), p.y()))), 50.0);  // not the altitude
}

TEST(LrfModel, AWallOccludesTheGroundBehindIt) {
  // A 2 km wall at x = 1000 seen by a beam tilted 40° towards +x from 1 km over the floor.
  auto terrain = std::make_shared<StepTerrain>(1000.0, 0.0, 2000.0);
  LrfOptions o;
  o.T_CL.linear() = so3::Exp(Eigen::Vector3d(0.0, 40.0 * M_PI / 180.0, 0.0));
  const Eigen::Isometry3d T_IC = Eigen::Isometry3d::Identity();
  LrfModel lrf(o, T_IC, terrain, 1, false);
  const Eigen::Isometry3d T_WI = downPose({500, 0, 1000}, T_IC);
  const Eigen::Vector3d d = (T_WI * o.T_CL).linear().col(2);
  ASSERT_GT(d.x(), 0.0);
  const auto hit = lrf.beamHit(T_WI);
  ASSERT_TRUE(hit);
  // The beam meets the wall face at x = 1000 (at z ≈ 404 m), before the floor at x = 1339
  // that lies behind it.
  EXPECT_NEAR(hit->distance, 500.0 / d.x(), 1e-9);
  EXPECT_NEAR(hit->point.x(), 1000.0, 1e-9);
  EXPECT_GT(hit->point.z(), 0.0);
}

TEST(LrfModel, NoReadingOutsideItsLimits) {
  auto terrain = std::make_shared<PlaneTerrain>(0.0);
  LrfOptions o;
  const Eigen::Isometry3d T_IC = Eigen::Isometry3d::Identity();
  LrfModel lrf(o, T_IC, terrain, 1, true);
  EXPECT_FALSE(lrf.measure(0, downPose({0, 0, 5.0}, T_IC)));      // below 10 m
  EXPECT_FALSE(lrf.measure(0, downPose({0, 0, 14001.0}, T_IC)));  // beyond 14 km
  EXPECT_TRUE(lrf.measure(0, downPose({0, 0, 13990.0}, T_IC)));
  // Looking up: no terrain at all along the beam.
  Eigen::Isometry3d up = Eigen::Isometry3d::Identity();
  up.translation() = Eigen::Vector3d(0, 0, 100);
  EXPECT_FALSE(lrf.measure(0, up));
}

TEST(LrfModel, NoiseIsGaussianWithTheConfiguredSigma) {
  auto terrain = std::make_shared<PlaneTerrain>(0.0);
  LrfOptions o;
  o.sigma = 1.0;
  const Eigen::Isometry3d T_IC = Eigen::Isometry3d::Identity();
  LrfModel lrf(o, T_IC, terrain, 77, true);
  const Eigen::Isometry3d T = downPose({0, 0, 8000.0}, T_IC);
  const int n = 100000;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < n; ++k) {
    const double e = lrf.measure(k * 0.1, T)->range - 8000.0;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(sd, 1.0, 0.03);
  EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(n));

  LrfModel same(o, T_IC, terrain, 77, true), other(o, T_IC, terrain, 78, true);
  LrfModel again(o, T_IC, terrain, 77, true);
  EXPECT_EQ(same.measure(0, T)->range, again.measure(0, T)->range);
  EXPECT_NE(same.measure(0, T)->range, other.measure(0, T)->range);
}

}  // namespace
}  // namespace sirvio::sim

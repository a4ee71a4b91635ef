#include "core/lrf_beam.h"

#include <gtest/gtest.h>

#include "core/so3.h"

namespace sirvio {
namespace {

// Values hold to rounding of a few unit products (|x| <= 1e4): far tighter than any
// mounting or projection error would be.
constexpr double kTight = 1e-12;

TEST(LrfBeam, DefaultIsTheOpticalAxis) {
  const LrfBeam axis;
  EXPECT_EQ(axis.origin_C(), Eigen::Vector3d::Zero());
  EXPECT_EQ(axis.direction_C(), Eigen::Vector3d::UnitZ());
  EXPECT_EQ(axis.pointAt(1234.5), Eigen::Vector3d(0, 0, 1234.5));
  const LrfBeam same(Eigen::Isometry3d::Identity());
  EXPECT_EQ(same.direction_C(), axis.direction_C());
}

TEST(LrfBeam, FollowsTheMountingTransform) {
  Eigen::Isometry3d T_CL = Eigen::Isometry3d::Identity();
  T_CL.linear() = so3::Exp(Eigen::Vector3d(0.02, -0.03, 0.5));
  T_CL.translation() = Eigen::Vector3d(0.1, 0.05, 0.0);
  const LrfBeam beam(T_CL);
  EXPECT_LT((beam.origin_C() - T_CL.translation()).norm(), kTight);
  // The beam is the LRF's z axis: the point 100 m along it is T_CL·[0, 0, 100].
  EXPECT_LT((beam.pointAt(100.0) - T_CL * Eigen::Vector3d(0, 0, 100)).norm(), kTight);
  EXPECT_NEAR(beam.direction_C().norm(), 1.0, kTight);
}

TEST(LrfBeam, AlignedBeamLightsThePrincipalPoint) {
  const PinholeCamera camera = PinholeCamera::fromHorizontalFov(640, 480, M_PI / 2.0);
  const LrfBeam axis;
  for (const std::optional<double> range : {std::optional<double>(), std::optional<double>(300.0)}) {
    const auto uv = axis.pixel(camera, range);
    ASSERT_TRUE(uv);
    EXPECT_NEAR(uv->x(), 320.0, kTight);
    EXPECT_NEAR(uv->y(), 240.0, kTight);
  }
}

TEST(LrfBeam, OffsetBeamPixelMovesWithRangeAndLeavesTheImage) {
  const PinholeCamera camera = PinholeCamera::fromHorizontalFov(640, 480, M_PI / 2.0);
  Eigen::Isometry3d T_CL = Eigen::Isometry3d::Identity();
  T_CL.translation() = Eigen::Vector3d(1.0, 0.0, 0.0);  // 1 m to the right, parallel
  const LrfBeam beam(T_CL);
  // f = 320 px: at 100 m the spot is 1 m right, 3.2 px; at infinity it is the centre.
  EXPECT_NEAR(beam.pixel(camera, 100.0)->x(), 323.2, 1e-9);
  EXPECT_NEAR(beam.pixel(camera, std::nullopt)->x(), 320.0, kTight);
  // Pointing backwards: no pixel.
  T_CL.linear() = so3::Exp(Eigen::Vector3d(0.0, M_PI, 0.0));
  EXPECT_FALSE(LrfBeam(T_CL).pixel(camera, 100.0));
}

}  // namespace
}  // namespace sirvio

#include "core/pinhole_camera.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "test/support/jacobian_check.h"

namespace sirvio {
namespace {

PinholeCamera euRoCCam0() {
  // EuRoC MAV cam0 intrinsics and distortion.
  return PinholeCamera(752, 480, 458.654, 457.296, 367.215, 248.375,
                       RadTanDistortion{-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
}

TEST(PinholeCamera, FromHorizontalFovPutsTheAxisOnAPixel) {
  const PinholeCamera cam = PinholeCamera::fromHorizontalFov(640, 480, M_PI / 2);
  EXPECT_NEAR(cam.fx(), 320.0, 1e-12);
  EXPECT_NEAR(cam.fy(), 320.0, 1e-12);
  EXPECT_EQ(cam.cx(), 320.0);
  EXPECT_EQ(cam.cy(), 240.0);
  EXPECT_NEAR(cam.horizontalFov(), M_PI / 2, 1e-12);
  Eigen::Vector2d uv;
  ASSERT_TRUE(cam.project(Eigen::Vector3d(0, 0, 5), &uv));
  EXPECT_EQ(uv, Eigen::Vector2d(320.0, 240.0));
  // A point 45° to the right lands on the image's right edge.
  ASSERT_TRUE(cam.project(Eigen::Vector3d(1, 0, 1), &uv));
  EXPECT_NEAR(uv.x(), 640.0, 1e-12);
}

TEST(PinholeCamera, ProjectUnprojectRoundTrip) {
  for (const PinholeCamera& cam : {PinholeCamera::fromHorizontalFov(640, 480, M_PI / 2), euRoCCam0()}) {
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> u(0.0, cam.width() - 1.0), v(0.0, cam.height() - 1.0);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector2d px(u(rng), v(rng));
      const Eigen::Vector3d bearing = cam.unproject(px);
      EXPECT_EQ(bearing.z(), 1.0);
      Eigen::Vector2d back;
      ASSERT_TRUE(cam.project(bearing * 37.0, &back));
      EXPECT_LT((back - px).norm(), 1e-9) << px.transpose();
    }
  }
}

TEST(PinholeCamera, DistortionRoundTrip) {
  const PinholeCamera cam = euRoCCam0();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> xy(-0.6, 0.6);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d p(xy(rng), xy(rng));
    EXPECT_LT((cam.undistort(cam.distort(p)) - p).norm(), 1e-9);
  }
}

TEST(PinholeCamera, RejectsPointsBehindTheCamera) {
  const PinholeCamera cam = PinholeCamera::fromHorizontalFov(640, 480, M_PI / 2);
  Eigen::Vector2d uv(-1, -1);
  EXPECT_FALSE(cam.project(Eigen::Vector3d(0, 0, -1), &uv));
  EXPECT_FALSE(cam.project(Eigen::Vector3d(1, 0, 0), &uv));
  EXPECT_EQ(uv, Eigen::Vector2d(-1, -1));
}

TEST(PinholeCamera, ProjectionJacobianMatchesNumeric) {
  for (const PinholeCamera& cam : {PinholeCamera::fromHorizontalFov(640, 480, M_PI / 2), euRoCCam0()}) {
    std::mt19937 rng(6);
    std::uniform_real_distribution<double> xy(-3.0, 3.0), z(0.5, 10.0);
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d p(xy(rng), xy(rng), z(rng));
      Eigen::Vector2d uv;
      Eigen::Matrix<double, 2, 3> J;
      ASSERT_TRUE(cam.project(p, &uv, &J));
      auto f = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
        Eigen::Vector2d out;
        cam.project(p + d, &out);
        return out;
      };
      expectJacobianNear(J, f, 3, 1e-7);
    }
  }
}

TEST(PinholeCamera, RejectsBadIntrinsics) {
  EXPECT_THROW(PinholeCamera(0, 480, 300, 300, 320, 240), Error);
  EXPECT_THROW(PinholeCamera(640, 480, -1, 300, 320, 240), Error);
  EXPECT_THROW(PinholeCamera(640, 480, std::nan(""), 300, 320, 240), Error);
  EXPECT_THROW(PinholeCamera::fromHorizontalFov(640, 480, 0.0), Error);
}

}  // namespace
}  // namespace sirvio

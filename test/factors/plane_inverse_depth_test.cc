#include "factors/plane_inverse_depth.h"

#include <gtest/gtest.h>

#include "test/factors/visual_test_scene.h"

namespace sirvio {
namespace {

// An off-centre camera and a tilted LRF, as the Jacobians must hold for any mount.
const Eigen::Isometry3d kTIC = test::makePose(
    test::nadirCameraInImu() * so3::Exp(Eigen::Vector3d(0.02, -0.01, 0.05)),
    Eigen::Vector3d(0.2, 0.1, -0.1));
const LrfBeam kBeam(test::makePose(so3::Exp(Eigen::Vector3d(0.01, 0.015, 0.0)),
                                   Eigen::Vector3d(0.05, 0.0, 0.0)));

TEST(PlaneInverseDepth, JacobiansMatchNumericDifferentiation) {
  std::mt19937_64 rng(41);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T = test::randomImuPose(rng, test::uniform(rng, 300.0, 12000.0), 0.2);
    const Eigen::Vector2d z(test::uniform(rng, -0.4, 0.4), test::uniform(rng, -0.3, 0.3));
    const double h = test::uniform(rng, -50.0, 50.0);
    const double altitude = T.translation().z() - h;
    for (const std::optional<double> range :
         {std::optional<double>(), std::optional<double>(altitude * 1.02)}) {
      const PlaneDepth d = planeInverseDepth(T, kTIC, z, h, range, kBeam);
      ASSERT_TRUE(d.valid);
      // The depth along the optical axis is near the altitude (tilts ≤ 0.2 rad, |z| ≤ 0.4).
      EXPECT_NEAR(1.0 / d.rho, altitude, 0.3 * altitude);
      auto f_pose = [&](const Eigen::VectorXd& x) {
        return Eigen::VectorXd::Constant(
            1, planeInverseDepth(test::perturb(T, x), kTIC, z, h, range, kBeam).rho);
      };
      auto f_z = [&](const Eigen::VectorXd& x) {
        return Eigen::VectorXd::Constant(1, planeInverseDepth(T, kTIC, z + x, h, range, kBeam).rho);
      };
      // jacobianNear's tolerance is absolute below |J| = 1: scale it with ρ.
      const double tol = 1e-6 * d.rho;
      expectJacobianNear(Eigen::MatrixXd(d.J_pose), f_pose, 6, tol, 1e-4);
      expectJacobianNear(Eigen::MatrixXd(d.J_z), f_z, 2, tol, 1e-4);
      // The LRF plane does not depend on the position; the pose-prior plane does.
      if (range) {
        EXPECT_EQ(d.J_pose.leftCols<3>().norm(), 0.0);
        auto f_r = [&](const Eigen::VectorXd& x) {
          return Eigen::VectorXd::Constant(
              1, planeInverseDepth(T, kTIC, z, h, *range + x[0], kBeam).rho);
        };
        expectJacobianNear(Eigen::MatrixXd::Constant(1, 1, d.J_range), f_r, 1,
                           1e-4 * std::abs(d.J_range), 1e-2);
      } else {
        EXPECT_GT(std::abs(d.J_pose(0, 2)), 0.5 * d.rho / altitude);
      }
    }
  }
}

TEST(PlaneInverseDepth, RaysThatMissThePlaneAreInvalid) {
  // A camera looking up (the IMU upside down) never meets the ground below it.
  const Eigen::Isometry3d T = test::makePose(so3::Exp(Eigen::Vector3d(M_PI, 0.0, 0.0)),
                                             Eigen::Vector3d(0.0, 0.0, 1000.0));
  EXPECT_FALSE(planeInverseDepth(T, kTIC, Eigen::Vector2d::Zero(), 0.0, std::nullopt, kBeam).valid);
  // A ground plane above the camera.
  const Eigen::Isometry3d level = test::makePose(Eigen::Matrix3d::Identity(),
                                                 Eigen::Vector3d(0.0, 0.0, 1000.0));
  EXPECT_FALSE(
      planeInverseDepth(level, kTIC, Eigen::Vector2d::Zero(), 2000.0, std::nullopt, kBeam).valid);
  EXPECT_TRUE(
      planeInverseDepth(level, kTIC, Eigen::Vector2d::Zero(), 0.0, std::nullopt, kBeam).valid);
}

}  // namespace
}  // namespace sirvio

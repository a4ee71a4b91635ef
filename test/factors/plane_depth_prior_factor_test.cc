#include "factors/plane_depth_prior_factor.h"

#include <gtest/gtest.h>

#include "factors/plane_inverse_depth.h"
#include "test/factors/visual_test_scene.h"

namespace sirvio {
namespace {

const Eigen::Isometry3d kTIC = test::makePose(
    test::nadirCameraInImu() * so3::Exp(Eigen::Vector3d(-0.03, 0.02, 0.04)),
    Eigen::Vector3d(0.1, -0.2, 0.15));
const LrfBeam kBeam(test::makePose(so3::Exp(Eigen::Vector3d(0.02, -0.01, 0.0)),
                                   Eigen::Vector3d(0.0, 0.08, 0.0)));

struct Case {
  Eigen::Isometry3d T_WIa;
  Eigen::Vector2d z;
  double range;
};

Case randomCase(std::mt19937_64& rng) {
  Case c;
  c.T_WIa = test::randomImuPose(rng, test::uniform(rng, 200.0, 12000.0), 0.2);
  c.z = Eigen::Vector2d(test::uniform(rng, -0.5, 0.5), test::uniform(rng, -0.4, 0.4));
  c.range = c.T_WIa.translation().z() * test::uniform(rng, 0.9, 1.1);
  return c;
}

// The prior is the EKF's initialization: zero residual at (z, ρ_plane), and the residual is
// ρ − ρ_plane everywhere, for both planes.
TEST(PlaneDepthPriorFactor, ResidualIsTheDistanceToThePlaneDepth) {
  std::mt19937_64 rng(43);
  for (int trial = 0; trial < 50; ++trial) {
    const Case c = randomCase(rng);
    const PlaneDepth lrf = planeInverseDepth(c.T_WIa, kTIC, c.z, 0.0, c.range, kBeam);
    ASSERT_TRUE(lrf.valid);
    PlaneDepthPrior prior;
    prior.range = c.range;
    double r = 1.0;
    ASSERT_TRUE(planeDepthPriorResidual(prior, Eigen::Vector3d(c.z.x(), c.z.y(), lrf.rho),
                                        c.T_WIa, kTIC, kBeam, &r));
    EXPECT_NEAR(r, 0.0, 1e-12 * lrf.rho);
    ASSERT_TRUE(planeDepthPriorResidual(prior, Eigen::Vector3d(c.z.x(), c.z.y(), 2.0 * lrf.rho),
                                        c.T_WIa, kTIC, kBeam, &r));
    EXPECT_NEAR(r, lrf.rho, 1e-12 * lrf.rho);

    // The fixed plane: D₀ of the pose prior at creation; moving the anchor later changes nothing.
    const PlaneDepth ground = planeInverseDepth(c.T_WIa, kTIC, c.z, 0.0, std::nullopt, kBeam);
    ASSERT_TRUE(ground.valid);
    PlaneDepthPrior fixed;
    fixed.plane = PlaneDepthPrior::Plane::kFixedDepth;
    fixed.depth = -(c.T_WIa * kTIC).translation().z();
    const Eigen::Vector3d f(c.z.x(), c.z.y(), ground.rho);
    ASSERT_TRUE(planeDepthPriorResidual(fixed, f, c.T_WIa, kTIC, kBeam, &r));
    EXPECT_NEAR(r, 0.0, 1e-12 * ground.rho);
    Eigen::Isometry3d moved = c.T_WIa;
    moved.translation() += Eigen::Vector3d(30.0, -20.0, 500.0);
    ASSERT_TRUE(planeDepthPriorResidual(fixed, f, moved, kTIC, kBeam, &r));
    EXPECT_EQ(r, 0.0);
  }
}

TEST(PlaneDepthPriorFactor, JacobiansMatchNumericDifferentiation) {
  std::mt19937_64 rng(44);
  for (int trial = 0; trial < 20; ++trial) {
    const Case c = randomCase(rng);
    for (const auto plane : {PlaneDepthPrior::Plane::kLrfHit, PlaneDepthPrior::Plane::kFixedDepth}) {
      PlaneDepthPrior prior;
      prior.plane = plane;
      prior.range = c.range;
      prior.depth = -1.03 * c.T_WIa.translation().z();  // the ground below: D < 0 as N
      const Eigen::Vector3d f(c.z.x() + 0.01, c.z.y() - 0.02, 1.1 / c.range);
      Eigen::Matrix<double, 1, 6> J_pose;
      Eigen::RowVector3d J_f;
      double r;
      ASSERT_TRUE(planeDepthPriorResidual(prior, f, c.T_WIa, kTIC, kBeam, &r, &J_pose, &J_f));
      auto r_pose = [&](const Eigen::VectorXd& x) {
        double out;
        planeDepthPriorResidual(prior, f, test::perturb(c.T_WIa, x), kTIC, kBeam, &out);
        return Eigen::VectorXd::Constant(1, out);
      };
      auto r_f = [&](const Eigen::VectorXd& x) {
        double out;
        planeDepthPriorResidual(prior, f + x, c.T_WIa, kTIC, kBeam, &out);
        return Eigen::VectorXd::Constant(1, out);
      };
      // jacobianNear's tolerance is absolute below |J| = 1: scale it with ρ.
      expectJacobianNear(Eigen::MatrixXd(J_pose), r_pose, 6, 1e-6 * f.z(), 1e-4);
      expectJacobianNear(Eigen::MatrixXd(J_f), r_f, 3, 1e-9, 1e-4);
      EXPECT_EQ(J_pose.leftCols<3>().norm(), 0.0);  // neither plane reads the position
      EXPECT_GT(J_pose.rightCols<3>().norm(), 1e-3 * f.z());

      // The Ceres wrapper: whitened, its ambient Jacobians through PoseManifold.
      prior.sigma = 0.5 * f.z();
      const PlaneDepthPriorCostFunction cost(prior, kTIC, kBeam);
      std::vector<double> pose = test::poseBlock(c.T_WIa);
      const double* blocks[] = {pose.data(), f.data()};
      double whitened;
      ASSERT_TRUE(cost.Evaluate(blocks, &whitened, nullptr));
      EXPECT_NEAR(whitened, r / prior.sigma, 1e-12 * std::abs(r / prior.sigma) + 1e-15);
      EXPECT_TRUE(test::passesGradientChecker(cost, {pose.data(), f.data()},
                                              test::poseManifolds({true, false}),
                                              test::visualGradientCheck()));
    }
  }
}

// A plane depth D = 0 (a beam parallel to the ground) cannot be evaluated.
TEST(PlaneDepthPriorFactor, ZeroPlaneDepthIsRefused) {
  PlaneDepthPrior prior;
  prior.plane = PlaneDepthPrior::Plane::kFixedDepth;
  prior.depth = 0.0;
  double r = 7.0;
  EXPECT_FALSE(planeDepthPriorResidual(prior, Eigen::Vector3d(0.0, 0.0, 1e-3),
                                       Eigen::Isometry3d::Identity(), kTIC, kBeam, &r));
  EXPECT_EQ(r, 7.0);
}

}  // namespace
}  // namespace sirvio

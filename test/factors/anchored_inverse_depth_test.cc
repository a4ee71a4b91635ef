#include "factors/anchored_inverse_depth.h"

#include <gtest/gtest.h>

#include "test/factors/visual_test_scene.h"

namespace sirvio {
namespace {

using test::perturb;

TEST(AnchoredInverseDepth, PointInAnchorAndBack) {
  const InverseDepthFeature f(0.3, -0.2, 1.0 / 250.0);
  const Eigen::Vector3d p = f.pointInAnchor();
  EXPECT_NEAR(p.z(), 250.0, 1e-12);
  EXPECT_NEAR(p.x(), 0.3 * 250.0, 1e-12);
  const InverseDepthFeature back = InverseDepthFeature::fromPointInAnchor(p);
  EXPECT_NEAR(back.alpha, f.alpha, 1e-15);
  EXPECT_NEAR(back.beta, f.beta, 1e-15);
  EXPECT_NEAR(back.rho, f.rho, 1e-18);
  const double block[3] = {0.1, 0.2, 0.3};
  EXPECT_EQ(InverseDepthFeature(block).vector(), Eigen::Vector3d(0.1, 0.2, 0.3));
}

// p_W = p_WCa + R_WCa [α, β, 1]ᵀ/ρ (docs/architecture.md, "Conventions"), and
// featureFromWorldPoint inverts it.
TEST(AnchoredInverseDepth, WorldPointMatchesTheDefinitionAndRoundTrips) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Isometry3d T_IC = test::randomExtrinsics(rng);
    const Eigen::Isometry3d T_WI = test::randomImuPose(rng, test::uniform(rng, 200, 12000), 0.3);
    const InverseDepthFeature f(test::uniform(rng, -1, 1), test::uniform(rng, -0.75, 0.75),
                                1.0 / test::uniform(rng, 100, 20000));
    const Eigen::Isometry3d T_WC = cameraPose(T_WI, T_IC);
    const Eigen::Vector3d expected = T_WC.translation() + T_WC.linear() * f.bearing() / f.rho;
    const Eigen::Vector3d p_W = featureWorldPoint(f, T_WI, T_IC);
    EXPECT_LT((p_W - expected).norm(), 1e-9 * expected.norm());
    const InverseDepthFeature back = featureFromWorldPoint(p_W, T_WI, T_IC);
    EXPECT_LT((back.vector() - f.vector()).cwiseQuotient(Eigen::Vector3d(1, 1, f.rho)).norm(),
              1e-9);
  }
}

// Jacobians of p_W w.r.t. the anchor pose, the feature and T_IC; cases cycle through generic
// states, tiny rotations (level IMU, exact nadir mount), image-border features and far points.
TEST(AnchoredInverseDepth, WorldPointJacobiansMatchCentralDifferences) {
  std::mt19937_64 rng(12);
  for (int trial = 0; trial < 80; ++trial) {
    const int kind = trial % 4;
    Eigen::Isometry3d T_IC = test::randomExtrinsics(rng);
    Eigen::Isometry3d T_WI = test::randomImuPose(rng, test::uniform(rng, 200, 12000), 0.5);
    double depth = test::uniform(rng, 200, 15000);
    Eigen::Vector2d ab(test::uniform(rng, -1, 1), test::uniform(rng, -0.75, 0.75));
    if (kind == 1) {
      T_IC.linear() = test::nadirCameraInImu() * so3::Exp(test::randomVector(rng, 1e-9));
      T_WI.linear() = so3::Exp(test::randomVector(rng, 1e-8));
    } else if (kind == 2) {
      ab = Eigen::Vector2d(trial % 8 < 4 ? 0.999 : -0.999, trial % 3 == 0 ? 0.749 : -0.749);
    } else if (kind == 3) {
      depth = test::uniform(rng, 1e5, 1e7);
    }
    const InverseDepthFeature f(ab.x(), ab.y(), 1.0 / depth);
    Matrix36 J_anchor, J_extrinsic;
    Eigen::Matrix3d J_feature;
    featureWorldPoint(f, T_WI, T_IC, &J_anchor, &J_feature, &J_extrinsic);

    Eigen::VectorXd pose_scales(6);
    pose_scales << depth, depth, depth, 1, 1, 1;  // metres of translation ~ radians × depth
    EXPECT_TRUE(test::scaledJacobianNear(
        J_anchor,
        [&](const Eigen::VectorXd& d) {
          return Eigen::VectorXd(featureWorldPoint(f, perturb(T_WI, d), T_IC));
        },
        pose_scales))
        << "kind " << kind;
    EXPECT_TRUE(test::scaledJacobianNear(
        J_extrinsic,
        [&](const Eigen::VectorXd& d) {
          return Eigen::VectorXd(featureWorldPoint(f, T_WI, perturb(T_IC, d)));
        },
        pose_scales))
        << "kind " << kind;
    EXPECT_TRUE(test::scaledJacobianNear(
        J_feature,
        [&](const Eigen::VectorXd& d) {
          return Eigen::VectorXd(
              featureWorldPoint(InverseDepthFeature(f.vector() + d), T_WI, T_IC));
        },
        Eigen::Vector3d(1.0, 1.0, f.rho)))
        << "kind " << kind;
  }
}

TEST(AnchoredInverseDepth, IsometryFromPoseBlockReadsPoseAndNormalizes) {
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T = test::randomImuPose(rng, 5000.0, 3.0);
    std::vector<double> x = test::poseBlock(T);
    for (int k = 3; k < 7; ++k) x[k] *= 1.001;  // Ceres may hand over a non-unit q
    const Eigen::Isometry3d back = isometryFromPoseBlock(x.data());
    EXPECT_LT((back.linear() - T.linear()).norm(), 1e-14);
    EXPECT_EQ(back.translation(), T.translation());
    EXPECT_EQ(back.matrix().row(3), Eigen::RowVector4d(0, 0, 0, 1));
  }
}

}  // namespace
}  // namespace sirvio

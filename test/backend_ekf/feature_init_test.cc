#include "backend_ekf/feature_init.h"

#include <gtest/gtest.h>

#include "test/backend_ekf/ekf_test_state.h"
#include "test/support/jacobian_check.h"

namespace sirvio::test {
namespace {

const Eigen::Isometry3d kTIC = [] {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = so3::Exp(Eigen::Vector3d(0.02, -0.01, 0.05));
  T.translation() = Eigen::Vector3d(0.2, 0.1, -0.1);
  return T;
}();
const LrfBeam kBeam = [] {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = so3::Exp(Eigen::Vector3d(0.01, 0.015, 0.0));
  T.translation() = Eigen::Vector3d(0.05, 0.0, 0.0);
  return LrfBeam(T);
}();

// The new block's covariance is the linearized transform of the state's and the
// measurement's: P_ff = G_x P G_xᵀ + G_z R G_zᵀ + σ_plane², P_fx = G_x P, with G from numeric
// differentiation of the initialization through the state's boxplus.
TEST(FeatureInitTest, LrfPlaneAugmentationIsTheLinearizedTransform) {
  EkfState s = testState(2, 11, kTIC);
  const int64_t anchor = 200000000;
  const Eigen::Vector2d z(0.1, 0.05);
  DepthPrior prior;
  prior.kind = DepthPrior::Kind::kLrfPlane;
  prior.range = 995.0;
  prior.sigma_range = 1.0;
  prior.depth_sigma_ratio = 0.5;
  const double sigma_z = 0.002;
  const EkfState before = s;
  ASSERT_TRUE(initializePlanarFeature(&s, 9, z, anchor, kTIC, kBeam, sigma_z, prior));
  const int n = before.dim();
  auto g_x = [&](const Eigen::VectorXd& d) {
    EkfState t = before;
    t.plus(d);
    const PlaneDepth pd = planeInverseDepth(t.clone(anchor)->T_WI, kTIC, z, 0.0, prior.range, kBeam);
    return Eigen::VectorXd(Eigen::Vector3d(z.x(), z.y(), pd.rho));
  };
  auto g_m = [&](const Eigen::VectorXd& m) {  // [z, r]
    const PlaneDepth pd = planeInverseDepth(before.clone(anchor)->T_WI, kTIC, z + m.head<2>(),
                                            0.0, prior.range + m[2], kBeam);
    return Eigen::VectorXd(Eigen::Vector3d(z.x() + m[0], z.y() + m[1], pd.rho));
  };
  const Eigen::MatrixXd Gx = numericJacobian(g_x, n, 1e-5);
  const Eigen::MatrixXd Gm = numericJacobian(g_m, 3, 1e-4);
  const Eigen::Matrix3d R = Eigen::Vector3d(sigma_z * sigma_z, sigma_z * sigma_z, 1.0).asDiagonal();
  const double rho = s.feature(9)->f.rho;
  Eigen::Matrix3d P_ff = Gx * before.covariance() * Gx.transpose() + Gm * R * Gm.transpose();
  P_ff(2, 2) += 0.25 * rho * rho;
  const int k = s.feature(9)->index;
  const Eigen::MatrixXd& P = s.covariance();
  EXPECT_LT((P.block<3, 3>(k, k) - P_ff).cwiseAbs().maxCoeff(), 1e-6 * P_ff.cwiseAbs().maxCoeff());
  const Eigen::MatrixXd P_fx = Gx * before.covariance();
  EXPECT_LT((P.block(k, 0, 3, n) - P_fx).cwiseAbs().maxCoeff(),
            1e-6 * std::max(1e-12, P_fx.cwiseAbs().maxCoeff()));
  EXPECT_GT(P_fx.cwiseAbs().maxCoeff(), 0.0);  // the attitude correlation is there
}

TEST(FeatureInitTest, RangeFeatureUsesInitRangeFeatureUncorrelated) {
  EkfState s = testState(1, 12, kTIC);
  ASSERT_TRUE(initializeRangeFeature(&s, 5, 1000.0, 0, kBeam, 1.0, 0.002));
  const FeatureBlock& f = *s.feature(5);
  EXPECT_TRUE(f.is_range_feature);
  EXPECT_EQ(f.anchor_ns, 0);
  // The lit point o + r·d in the anchor camera.
  EXPECT_LT((f.f.pointInAnchor() - kBeam.pointAt(1000.0)).norm(), 1e-6);
  const Eigen::MatrixXd& P = s.covariance();
  EXPECT_EQ(P.block(f.index, 0, 3, f.index).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NEAR(std::sqrt(P(f.index + 2, f.index + 2)), 1.0 / (1000.0 * 1000.0), 1e-8);
  EXPECT_FALSE(initializeRangeFeature(&s, 6, 1000.0, 12345, kBeam, 1.0, 0.002));  // no clone
}

}  // namespace
}  // namespace sirvio::test

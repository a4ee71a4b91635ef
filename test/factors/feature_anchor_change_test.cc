#include "factors/feature_anchor_change.h"

#include <gtest/gtest.h>

#include "test/factors/visual_test_scene.h"

namespace sirvio {
namespace {

struct AnchorPair {
  Eigen::Isometry3d T_WIa, T_WIb, T_IC;
  InverseDepthFeature f;
};

// Two poses of a descent a few seconds apart (up to 300 m and 0.1 rad), and a feature seen
// from the first on the ground below.
AnchorPair randomPair(std::mt19937_64& rng) {
  AnchorPair s;
  const double altitude = test::uniform(rng, 200.0, 12000.0);
  s.T_WIa = test::randomImuPose(rng, altitude, 0.2);
  s.T_WIb = test::makePose(s.T_WIa.linear() * test::randomRotation(rng, 0.1),
                           s.T_WIa.translation() + test::randomVector(rng, 300.0));
  s.T_IC = test::randomExtrinsics(rng);
  s.f = InverseDepthFeature(test::uniform(rng, -0.4, 0.4), test::uniform(rng, -0.3, 0.3),
                            1.0 / (altitude * test::uniform(rng, 0.8, 1.2)));
  return s;
}

TEST(FeatureAnchorChange, KeepsTheWorldPoint) {
  std::mt19937_64 rng(51);
  for (int trial = 0; trial < 50; ++trial) {
    const AnchorPair s = randomPair(rng);
    const Reanchored r = reanchorFeature(s.f, s.T_WIa, s.T_WIb, s.T_IC);
    ASSERT_TRUE(r.valid);
    const Eigen::Vector3d p_W = featureWorldPoint(s.f, s.T_WIa, s.T_IC);
    EXPECT_LT((featureWorldPoint(r.f, s.T_WIb, s.T_IC) - p_W).norm(), 1e-9 * p_W.norm());
    // And back.
    const Reanchored back = reanchorFeature(r.f, s.T_WIb, s.T_WIa, s.T_IC);
    ASSERT_TRUE(back.valid);
    EXPECT_LT((back.f.vector() - s.f.vector()).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// The Jacobians of both poses (right perturbation, [δp δθ]) and of the feature, against
// numeric differentiation. jacobianNear is absolute below |J| = 1, so the output is taken as
// (α', β', ρ'/ρ'₀) and the feature input as (α, β, ρ/ρ₀): every entry is then O(1) or
// relative to its own scale, and an error in the small ρ rows cannot hide.
TEST(FeatureAnchorChange, JacobiansMatchNumericDifferentiation) {
  std::mt19937_64 rng(52);
  for (int trial = 0; trial < 20; ++trial) {
    const AnchorPair s = randomPair(rng);
    const Reanchored r = reanchorFeature(s.f, s.T_WIa, s.T_WIb, s.T_IC);
    ASSERT_TRUE(r.valid);
    const Eigen::Vector3d out_scale(1.0, 1.0, 1.0 / r.f.rho);
    const Eigen::Vector3d in_scale(1.0, 1.0, s.f.rho);
    auto scaled = [&](const InverseDepthFeature& f, const Eigen::Isometry3d& Ta,
                      const Eigen::Isometry3d& Tb) {
      return Eigen::VectorXd(
          reanchorFeature(f, Ta, Tb, s.T_IC).f.vector().cwiseProduct(out_scale));
    };
    auto f_a = [&](const Eigen::VectorXd& d) { return scaled(s.f, test::perturb(s.T_WIa, d), s.T_WIb); };
    auto f_b = [&](const Eigen::VectorXd& d) { return scaled(s.f, s.T_WIa, test::perturb(s.T_WIb, d)); };
    auto f_f = [&](const Eigen::VectorXd& d) {
      return scaled(InverseDepthFeature(s.f.vector() + d.cwiseProduct(in_scale)), s.T_WIa,
                    s.T_WIb);
    };
    const Eigen::Matrix3d S_out = out_scale.asDiagonal();
    expectJacobianNear(Eigen::MatrixXd(S_out * r.J_old_anchor), f_a, 6, 1e-7, 1e-4);
    expectJacobianNear(Eigen::MatrixXd(S_out * r.J_new_anchor), f_b, 6, 1e-7, 1e-4);
    expectJacobianNear(Eigen::MatrixXd(S_out * r.J_feature * in_scale.asDiagonal()), f_f, 3,
                       1e-7, 1e-4);
  }
}

TEST(FeatureAnchorChange, APointBehindTheNewCameraIsInvalid) {
  std::mt19937_64 rng(53);
  AnchorPair s = randomPair(rng);
  // The new pose below the ground point, looking down: the point is behind it.
  const Eigen::Vector3d p_W = featureWorldPoint(s.f, s.T_WIa, s.T_IC);
  s.T_WIb.translation() = p_W - Eigen::Vector3d(0.0, 0.0, 100.0);
  s.T_WIb.linear() = s.T_WIa.linear();
  EXPECT_FALSE(reanchorFeature(s.f, s.T_WIa, s.T_WIb, s.T_IC).valid);
}

}  // namespace
}  // namespace sirvio

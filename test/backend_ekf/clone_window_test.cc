#include "backend_ekf/clone_window.h"

#include <gtest/gtest.h>

#include "test/backend_ekf/ekf_test_state.h"
#include "test/support/jacobian_check.h"

namespace sirvio::test {
namespace {

const Eigen::Isometry3d kTIC = [] {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = so3::Exp(Eigen::Vector3d(-0.02, 0.01, 0.04));
  T.translation() = Eigen::Vector3d(0.1, 0.2, -0.05);
  return T;
}();

// Trimming the window re-anchors the oldest clone's features: the world point is the same,
// and so is its covariance (computed through featureWorldPoint's Jacobians before and after).
TEST(CloneWindowTest, TrimPreservesWorldPointAndItsCovariance) {
  EkfState s = testState(4, 14, kTIC);
  auto worldPoint = [&](const EkfState& st, uint64_t id, Eigen::Matrix3d* cov) {
    const FeatureBlock& f = *st.feature(id);
    const CloneBlock& a = *st.clone(f.anchor_ns);
    Matrix36 Ja;
    Eigen::Matrix3d Jf;
    const Eigen::Vector3d p = featureWorldPoint(f.f, a.T_WI, kTIC, &Ja, &Jf);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, st.dim());
    J.middleCols<6>(a.index) = Ja;
    J.middleCols<3>(f.index) = Jf;
    *cov = J * st.covariance() * J.transpose();
    return p;
  };
  Eigen::Matrix3d c0, c1;
  const Eigen::Vector3d p0 = worldPoint(s, 100, &c0);  // anchored at the oldest clone
  ASSERT_EQ(s.feature(100)->anchor_ns, 0);
  const int moved = trimWindow(&s, 2, kTIC);
  EXPECT_EQ(moved, 2);  // features 100 and 102
  EXPECT_EQ(s.clones().size(), 2u);
  EXPECT_EQ(s.clone(0), nullptr);
  EXPECT_EQ(s.feature(100)->anchor_ns, 200000000);
  const Eigen::Vector3d p1 = worldPoint(s, 100, &c1);
  EXPECT_LT((p1 - p0).norm(), 1e-9 * p0.norm());
  EXPECT_LT((c1 - c0).cwiseAbs().maxCoeff(), 1e-8 * c0.cwiseAbs().maxCoeff());
  EXPECT_TRUE(s.healthProblem().empty()) << s.healthProblem();
}

// A feature that cannot move to the newest clone (behind its camera) is removed first; the
// clone blocks after it in the covariance shift, and the next feature's re-anchoring must use
// their new indices (it used stale copies and wrote past the covariance: the ekf_bench abort).
TEST(CloneWindowTest, TrimAfterRemovingAFeatureUsesTheShiftedCloneIndices) {
  EkfState s = testState(4, 14, kTIC);
  // Feature 50 (first in id order), anchored at the oldest clone: 100 m below it, so in front
  // of that camera and behind the newest one below.
  FeatureBlock behind;
  behind.track_id = 50;
  behind.anchor_ns = 0;
  const Eigen::Vector3d p_W = s.clone(0)->T_WI.translation() - Eigen::Vector3d(0.0, 0.0, 100.0);
  behind.f = featureFromWorldPoint(p_W, s.clone(0)->T_WI, kTIC);
  s.addFeature(behind, Eigen::MatrixXd::Zero(3, s.dim()), Eigen::Matrix3d::Identity() * 1e-6);
  // The newest clone, 500 m lower, is inserted after every feature in the covariance.
  NavState low = s.imu();
  low.p_WI.z() -= 500.0;
  s.propagate(low, Matrix15::Identity(), Matrix15::Identity() * 1e-3);
  s.addClone(300000000);
  ASSERT_GT(s.clone(300000000)->index, s.feature(50)->index);
  const Eigen::Vector3d p100 = featureWorldPoint(s.feature(100)->f, s.clone(0)->T_WI, kTIC);

  const int moved = trimWindow(&s, 3, kTIC);
  EXPECT_EQ(moved, 2);  // 100 and 102; 50 is removed
  EXPECT_EQ(s.feature(50), nullptr);
  ASSERT_NE(s.feature(100), nullptr);
  EXPECT_EQ(s.feature(100)->anchor_ns, 300000000);
  const Eigen::Vector3d p100_after =
      featureWorldPoint(s.feature(100)->f, s.clone(300000000)->T_WI, kTIC);
  EXPECT_LT((p100_after - p100).norm(), 1e-9 * p100.norm());
  EXPECT_TRUE(s.healthProblem().empty()) << s.healthProblem();
}

}  // namespace
}  // namespace sirvio::test

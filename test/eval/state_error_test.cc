#include "eval/state_error.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/so3.h"

namespace sirvio {
namespace {

NavState state(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Quaterniond& q) {
  NavState s;
  s.t = 2.5;
  s.p_WI = p;
  s.v_WI = v;
  s.q_WI = q;
  return s;
}

TEST(StateError, TrueMinusEstimateAndNeesByHand) {
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  StateEstimate est;
  est.state = state({0.5, 2.0, 4.0}, {10.0, 0.0, -56.0}, q);
  est.covariance = Matrix15::Identity();
  est.covariance.diagonal().segment<3>(0) << 0.25, 1.0, 4.0;
  est.covariance.diagonal().segment<3>(3) << 1.0, 1.0, 1.0;
  est.covariance(3, 4) = est.covariance(4, 3) = 0.5;  // correlated x, y velocity
  const NavState truth = state({1.0, 2.0, 3.0}, {11.0, 1.0, -56.0}, q);

  const StateError e = stateError(truth, est);
  EXPECT_EQ(e.t, 2.5);
  EXPECT_EQ(e.p, Eigen::Vector3d(0.5, 0.0, -1.0));
  EXPECT_EQ(e.v, Eigen::Vector3d(1.0, 1.0, 0.0));
  // 0.5²/0.25 + 0 + 1²/4
  EXPECT_NEAR(e.nees_p, 1.25, 1e-15);
  // [1 1] [[1 .5][.5 1]]⁻¹ [1 1]ᵀ = 2 / 1.5
  EXPECT_NEAR(e.nees_v, 4.0 / 3.0, 1e-15);
  EXPECT_NEAR(e.nees_theta, 0.0, 1e-15);
  EXPECT_NEAR(e.sigma_p.z(), 2.0, 1e-15);
  EXPECT_TRUE(e.finite());
}

// The attitude error is δθ of R_true = R̂ Exp(δθ), expressed in the estimate's body frame:
// with R̂ a quarter turn about z, a left-perturbation or "estimate minus truth" reading gives
// a different vector.
TEST(StateError, AttitudeErrorIsTheRightPerturbation) {
  const Eigen::Quaterniond R_est(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d delta(0.01, -0.02, 0.03);
  StateEstimate est;
  est.state = state(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), R_est);
  est.covariance = Matrix15::Identity() * 1e-4;
  const NavState truth =
      state(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), so3::plus(R_est, delta));
  const StateError e = stateError(truth, est);
  EXPECT_LT((e.theta - delta).norm(), 1e-12);
  EXPECT_NEAR(e.nees_theta, delta.squaredNorm() / 1e-4, 1e-9);
  // A left perturbation of the same size is a different right perturbation.
  const NavState left = state(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                              Eigen::Quaterniond(so3::Exp(delta)) * R_est);
  EXPECT_GT((stateError(left, est).theta - delta).norm(), 0.02);
}

TEST(StateError, NeesIsNanForACovarianceNobodyComputedOrNotPositiveDefinite) {
  StateEstimate est;  // covariance NaN by default
  const NavState truth;
  const StateError e = stateError(truth, est);
  EXPECT_TRUE(std::isnan(e.nees_p));
  EXPECT_FALSE(e.finite());
  Eigen::Matrix3d P = Eigen::Matrix3d::Identity();
  P(2, 2) = -1.0;
  EXPECT_TRUE(std::isnan(nees(Eigen::Vector3d::Ones(), P)));
  EXPECT_NEAR(nees(Eigen::Vector3d(1, 2, 2), 4.0 * Eigen::Matrix3d::Identity()), 9.0 / 4.0, 1e-15);
}

}  // namespace
}  // namespace sirvio

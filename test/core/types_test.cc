#include "core/types.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/so3.h"

namespace sirvio {
namespace {

InitialState validPrior() {
  NavState s;
  s.t = 1.5;
  s.v_WI = Eigen::Vector3d(0, 0, -56);
  Matrix15 P = Matrix15::Identity();
  P(0, 1) = P(1, 0) = 0.5;
  return InitialState(s, P);
}

TEST(InitialState, AcceptsAFiniteStateWithAPositiveDefiniteCovariance) {
  EXPECT_NO_THROW(validPrior().validate("prior"));
}

TEST(InitialState, RefusesWhatNoFilterCanStartFrom) {
  auto expectRefused = [](InitialState p, const std::string& why) {
    try {
      p.validate("prior.yaml");
      ADD_FAILURE() << "accepted: " << why;
    } catch (const Error& e) {
      EXPECT_EQ(e.file(), "prior.yaml");
      EXPECT_NE(e.reason().find(why), std::string::npos) << e.what();
    }
  };
  InitialState p = validPrior();
  p.state.v_WI.x() = std::numeric_limits<double>::quiet_NaN();
  expectRefused(p, "not finite");
  p = validPrior();
  p.state.q_WI.coeffs() *= 2.0;
  expectRefused(p, "unit quaternion");
  p = validPrior();
  p.covariance(3, 4) = 0.1;  // (4, 3) stays 0
  expectRefused(p, "not symmetric");
  p = validPrior();
  p.covariance(7, 7) = -1e-6;
  expectRefused(p, "not positive definite");
  p = validPrior();
  p.covariance(2, 2) = std::numeric_limits<double>::infinity();
  expectRefused(p, "covariance is not finite");
}

TEST(StateEstimate, AnUncomputedCovarianceIsNaNNotIdentity) {
  const StateEstimate e;
  EXPECT_TRUE(e.covariance.array().isNaN().all());
}

TEST(NavStateBoxplus, PerturbsEachBlockInTheErrorStateOrderAndRotatesOnTheRight) {
  NavState x;
  x.p_WI = Eigen::Vector3d(1, 2, 3);
  x.v_WI = Eigen::Vector3d(0, 0, -56);
  x.q_WI = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  Vector15 d;
  for (int k = 0; k < 15; ++k) d[k] = 0.01 * (k + 1) * (k % 2 ? -1.0 : 1.0);
  const NavState y = boxplus(x, d);
  EXPECT_TRUE(y.p_WI.isApprox(x.p_WI + d.segment<3>(0)));
  EXPECT_TRUE(y.v_WI.isApprox(x.v_WI + d.segment<3>(3)));
  EXPECT_TRUE(y.q_WI.toRotationMatrix().isApprox(x.q_WI.toRotationMatrix() *
                                                 so3::Exp(d.segment<3>(6))));
  EXPECT_TRUE(y.b_g.isApprox(d.segment<3>(9)));
  EXPECT_TRUE(y.b_a.isApprox(d.segment<3>(12)));
  EXPECT_LT((boxminus(y, x) - d).norm(), 1e-12);
}

}  // namespace
}  // namespace sirvio

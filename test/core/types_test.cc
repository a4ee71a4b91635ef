#include "core/types.h"

#include <gtest/gtest.h>

#include "core/error.h"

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

}  // namespace
}  // namespace sirvio

#include "eval/initial_state.h"

#include <gtest/gtest.h>

#include <cmath>

#include "eval/state_error.h"

namespace sirvio {
namespace {

NavState truth() {
  NavState s;
  s.t = 0.0;
  s.p_WI = Eigen::Vector3d(15000.0, -3000.0, 12500.0);
  s.v_WI = Eigen::Vector3d(12.0, -9.0, -56.0);
  s.q_WI = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  s.b_g = Eigen::Vector3d(1e-4, 0, 0);
  return s;
}

TEST(InitialState, PerturbedIsThePapersPerturbationWithAMatchingCovariance) {
  const InitOptions o;
  const NavState x = truth();
  const InitialState prior = perturbedPrior(x, o, 3);
  prior.validate("test");
  EXPECT_EQ(prior.state.v_WI, Eigen::Vector3d(0, 0, -56));
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(std::abs(x.p_WI[i] - prior.state.p_WI[i]), 0.2 * std::abs(x.p_WI[i]), 1e-9);
  EXPECT_EQ(prior.state.b_g, x.b_g);
  StateEstimate est{prior.state, prior.covariance};
  const StateError e = stateError(x, est);
  EXPECT_NEAR(e.nees_p, 3.0, 1e-12);  // |δp_i| is exactly its σ_i
  EXPECT_NEAR(e.sigma_v.x(), 15.0, 1e-12);
  EXPECT_NEAR(e.sigma_theta.x(), M_PI / 180.0 / 3.0, 1e-15);

  // Same seed, same prior; another seed, another one.
  EXPECT_EQ(perturbedPrior(x, o, 3).state.q_WI.coeffs(), prior.state.q_WI.coeffs());
  EXPECT_NE(perturbedPrior(x, o, 4).state.q_WI.coeffs(), prior.state.q_WI.coeffs());
}

TEST(InitialState, AttitudeErrorsHaveTheirOneDegreeThreeSigma) {
  const InitOptions o;
  const NavState x = truth();
  const int n = 4000;
  Eigen::Vector3d sum2 = Eigen::Vector3d::Zero();
  int position_signs_positive = 0;
  for (int seed = 0; seed < n; ++seed) {
    const InitialState prior = perturbedPrior(x, o, seed);
    const StateError e = stateError(x, StateEstimate{prior.state, prior.covariance});
    sum2 += e.theta.cwiseAbs2();
    position_signs_positive += e.p.x() > 0.0;
  }
  const double sigma = M_PI / 180.0 / 3.0;
  // The sample σ of 4000 draws is within 3.5 · σ/√(2n) = 3.9 %.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::sqrt(sum2[i] / n), sigma, 0.039 * sigma) << i;
  EXPECT_NEAR(double(position_signs_positive) / n, 0.5, 0.03);
}

TEST(InitialState, TruthPriorIsTheTruthWithItsSigmas) {
  InitOptions o;
  o.truth_position_sigma = 2.0;
  const InitialState prior = truthPrior(truth(), o);
  prior.validate("test");
  EXPECT_EQ(prior.state.p_WI, truth().p_WI);
  EXPECT_EQ(prior.state.v_WI, truth().v_WI);
  EXPECT_EQ(prior.covariance(0, 0), 4.0);
  EXPECT_NEAR(prior.covariance(12, 12), 1e-4, 1e-18);
}

}  // namespace
}  // namespace sirvio

#include "backend_sliding/marginalizer.h"

#include <ceres/solver.h>
#include <gtest/gtest.h>

#include <functional>

#include "backend_sliding/covariance_recovery.h"
#include "backend_sliding/estimator_access.h"
#include "factors/pose_manifold.h"
#include "test/backend_sliding/sliding_test_support.h"

// Marginalization against the full batch: a window of noisy feature-level data (no state
// has left it yet) is solved in full; a copy has its oldest states marginalized one after
// the other, re-solving in between. Marginalizing at the optimum must keep the newest
// state's estimate and covariance; a prior with its cross terms dropped or built at a wrong
// linearization point must not.
namespace sirvio {
namespace {

struct Window {
  WindowState state;
  ImuLinks links;
};

void solve(Window& w, const WindowFactorBuilder& builder, ceres::Problem** keep = nullptr) {
  FactorCounts counts;
  const auto factors = builder.build(w.state, w.links, &counts);
  auto problem = builder.problem(w.state, factors);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = 100;
  so.function_tolerance = 1e-16;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem.get(), &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
}

struct Newest {
  NavState state;
  Matrix15 covariance;
};

Newest newestOf(Window& w, const WindowFactorBuilder& builder) {
  FactorCounts counts;
  const auto factors = builder.build(w.state, w.links, &counts);
  auto problem = builder.problem(w.state, factors);
  const NewestCovariance c = newestStateCovariance(*problem, w.state);
  EXPECT_TRUE(c.ok) << c.failure;
  return {w.state.newest().navState(), c.covariance};
}

// Marginalizes the oldest state `times` times, then solves; `corrupt` may damage each new
// prior. With `scale` > 0 every state is first moved by a seeded draw of scale × (2 cm,
// 5 mm/s, 1 mrad): away from the optimum, a nonlinear least-squares problem with non-zero
// residuals differs from the batch at first order (J(x₀)ᵀr ≠ J(x*)ᵀr), which the test
// reports; at the optimum (scale 0) the match is exact.
Newest marginalizeAndSolve(Window w, const WindowFactorBuilder& builder,
                           const SlidingOptions& options, int times, double scale,
                           const std::function<void(WindowState&)>& corrupt = nullptr) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> n(0.0, 1.0);
  auto perturb = [&](double s_scale) {
    for (auto& [id, f] : w.state.frames) {
      NavState s = f.navState();
      s.p_WI += s_scale * 0.02 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      s.v_WI += s_scale * 0.005 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      s.q_WI = so3::plus(s.q_WI, s_scale * 1e-3 * Eigen::Vector3d(n(rng), n(rng), n(rng)));
      f.setNavState(s);
    }
  };
  for (int k = 0; k < times; ++k) {
    if (scale > 0.0) perturb(scale);
    FactorCounts counts;
    const auto factors = builder.build(w.state, w.links, &counts);
    marginalizeOldest(w.state, w.links, factors, options, SensorOptions{}.camera.T_IC);
    if (corrupt) corrupt(w.state);
  }
  // The solve starts away from the optimum (2 cm, 5 mm/s, 1 mrad), so that it has to find it.
  perturb(1.0);
  solve(w, builder);
  return newestOf(w, builder);
}

// The prior with its off-diagonal blocks (between different parameter blocks) dropped.
void dropCrossTerms(WindowState& s) {
  const MarginalizationPrior& p = *s.prior->prior;
  const Eigen::MatrixXd H = p.jacobian().transpose() * p.jacobian();
  const Eigen::VectorXd g = p.jacobian().transpose() * p.r0();
  Eigen::MatrixXd Hd = Eigen::MatrixXd::Zero(H.rows(), H.cols());
  int offset = 0;
  for (const PriorBlock& b : p.blocks()) {
    const int n = b.tangentSize();
    Hd.block(offset, offset, n, n) = H.block(offset, offset, n, n);
    offset += n;
  }
  s.prior->prior = std::make_shared<MarginalizationPrior>(
      p.blocks(), std::vector<bool>(p.blocks().size(), false), p.linearizationPoint(), Hd, g);
}

// The prior's linearization point moved by 1 cm and 1 mrad on every pose (J and r₀ kept).
void shiftLinearizationPoint(WindowState& s) {
  const MarginalizationPrior& p = *s.prior->prior;
  std::vector<Eigen::VectorXd> x_lin = p.linearizationPoint();
  for (size_t k = 0; k < x_lin.size(); ++k)
    if (p.blocks()[k].kind == PriorBlock::Kind::kPose) {
      Eigen::Matrix<double, 6, 1> d;
      d << 0.01, -0.01, 0.01, 1e-3, -1e-3, 1e-3;
      x_lin[k] = posePlus(Eigen::Matrix<double, 7, 1>(x_lin[k]), d);
    }
  s.prior->prior = std::make_shared<MarginalizationPrior>(
      MarginalizationPrior::fromSquareRoot(p.blocks(), x_lin, p.jacobian(), p.r0()));
}

// `keep`: the features anchored at a leaving state that are still tracked move their anchor
// (an exact change of variable) instead of being eliminated; the batch is the same problem
// either way, so both must agree with it.
void checkFixedLagAgainstBatch(bool keep) {
  SensorOptions sensors;
  SlidingOptions options = test::testOptions();
  options.window_size = 100;  // nothing leaves while the window is recorded
  options.keep_tracked_features = keep ? "on" : "off";
  options.keyframe_max_interval = 0.2;
  SlidingWindowEstimator estimator(options, sensors);
  sim::SimulationStream stream(test::lowFlight(2.5), sensors, 11);
  std::mt19937_64 rng(5);
  test::RunHooks hooks = test::perturbedPriorHooks(rng);
  test::run(stream, estimator, hooks);
  ASSERT_FALSE(estimator.status().diverged()) << estimator.status().reason;

  Window full{SlidingWindowAccess::window(estimator), SlidingWindowAccess::imuLinks(estimator)};
  // The newest frame stays (a non-keyframe's factors would be dropped, not marginalized).
  full.state.newest().keyframe = true;
  ASSERT_GE(full.state.frames.size(), 10u);
  ASSERT_GE(full.state.features.size(), 10u);
  const WindowFactorBuilder builder(options, sensors);
  solve(full, builder);
  const Newest batch = newestOf(full, builder);

  const int times = 4;
  auto errors = [&](const Newest& n) {
    const auto e = test::stateError(n.state, batch.state);
    return Eigen::Vector3d(e.segment<3>(0).norm(), e.segment<3>(3).norm(),
                           e.segment<3>(6).norm());
  };
  const Newest fixed_lag = marginalizeAndSolve(full, builder, options, times, 0.0);
  const Newest no_cross = marginalizeAndSolve(full, builder, options, times, 0.0, dropCrossTerms);
  const Newest shifted =
      marginalizeAndSolve(full, builder, options, times, 0.0, shiftLinearizationPoint);
  const Newest off_optimum = marginalizeAndSolve(full, builder, options, times, 0.01);
  const Eigen::Vector3d e_ok = errors(fixed_lag), e_cross = errors(no_cross),
                        e_shift = errors(shifted), e_off = errors(off_optimum);
  std::printf("newest-state difference to batch (p m, v m/s, theta rad): fixed-lag %.2e %.2e "
              "%.2e, no cross terms %.2e %.2e %.2e, shifted x_lin %.2e %.2e %.2e; "
              "marginalized 0.2 mm / 0.01 mrad off the optimum %.2e %.2e %.2e\n",
              e_ok[0], e_ok[1], e_ok[2], e_cross[0], e_cross[1], e_cross[2], e_shift[0],
              e_shift[1], e_shift[2], e_off[0], e_off[1], e_off[2]);
  // The two solves stop at rounding level, which depends on where they start: 4.2e-9 m when
  // the window was recorded with normal Cholesky, 4.2e-8 m with Schur (the default). A
  // wrong linearization point misses by centimetres.
  const Eigen::Vector3d tol(1e-7, 1e-8, 1e-9);
  for (int k = 0; k < 3; ++k) EXPECT_LT(e_ok[k], tol[k]);
  // A prior at a wrong linearization point moves the estimate.
  EXPECT_GT(e_shift[0], 1e-3);
  // Off the optimum the difference stays at the size of the perturbation, not above.
  EXPECT_LT(e_off[0], 5e-3);
  // The covariance is the batch's; dropping the prior's cross terms ruins it (at the
  // optimum the estimate itself cannot tell: every term is stationary there).
  const double rel = (fixed_lag.covariance - batch.covariance).norm() / batch.covariance.norm();
  const double rel_cross =
      (no_cross.covariance - batch.covariance).norm() / batch.covariance.norm();
  std::printf("newest covariance relative difference: fixed-lag %.2e, no cross terms %.2e\n",
              rel, rel_cross);
  EXPECT_LT(rel, 1e-8);
  // 99% off when features are eliminated, 1.7% when kept (their blocks carry part of it).
  EXPECT_GT(rel_cross, 1e-3);
}

TEST(Marginalization, FixedLagNewestStateMatchesTheFullBatch) { checkFixedLagAgainstBatch(false); }

TEST(Marginalization, FixedLagWithMovedAnchorsMatchesTheFullBatch) {
  checkFixedLagAgainstBatch(true);
}

}  // namespace
}  // namespace sirvio

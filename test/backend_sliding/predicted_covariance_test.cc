#include "backend_sliding/predicted_covariance.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <set>

#include "backend_sliding/covariance_recovery.h"
#include "backend_sliding/estimator_access.h"
#include "backend_sliding/window_factors.h"
#include "core/so3.h"
#include "test/backend_sliding/sliding_test_support.h"

// The covariance the smoother reports for an image it does not solve (solve_images
// keyframes): its transition against numeric differentiation of the prediction, and the whole
// propagated covariance against the window's own recovery of the newest state tied to the
// last solved one by the IMU factor alone.
namespace sirvio {
namespace {

// One second of a turning, accelerating IMU at 200 Hz, preintegrated at biases b_g, b_a.
ImuPreintegration turningPreintegration(const Eigen::Vector3d& b_g, const Eigen::Vector3d& b_a) {
  ImuPreintegration pre(SensorOptions{}, b_g, b_a);
  for (int k = 0; k < 200; ++k) {
    const double t = 0.005 * k;
    const Eigen::Vector3d gyro(0.3 * std::sin(2.0 * t), -0.2 + 0.1 * t, 0.4 * std::cos(3.0 * t));
    const Eigen::Vector3d accel(1.0 + std::sin(t), -0.5 * t, 3.71 + 0.3 * std::cos(2.0 * t));
    pre.integrate(gyro, accel, 0.005);
  }
  return pre;
}

NavState someState(const Eigen::Vector3d& b_g, const Eigen::Vector3d& b_a) {
  NavState s;
  s.p_WI = {120.0, -40.0, 400.0};
  s.v_WI = {20.0, 6.0, -2.0};
  s.q_WI = so3::ExpQuaternion(Eigen::Vector3d(0.3, -0.2, 1.1));
  s.b_g = b_g;
  s.b_a = b_a;
  return s;
}

TEST(PredictedCovariance, TransitionMatchesNumericDifferentiation) {
  const Eigen::Vector3d b_g(0.01, -0.02, 0.005), b_a(0.05, 0.02, -0.03);
  const ImuPreintegration pre = turningPreintegration(b_g, b_a);
  for (const bool at_lin_biases : {true, false}) {
    // Away from the linearization biases the deltas are corrected to first order (predict).
    const NavState s =
        someState(at_lin_biases ? b_g : Eigen::Vector3d(b_g + Eigen::Vector3d(1e-3, 0, -2e-3)),
                  at_lin_biases ? b_a : Eigen::Vector3d(b_a + Eigen::Vector3d(0, 1e-2, 0)));
    const Matrix15 Phi = predictionTransition(s, pre);
    const NavState s_j = pre.predict(s);
    Matrix15 numeric;
    const double h = 1e-6;
    for (int k = 0; k < 15; ++k) {
      Vector15 d = Vector15::Zero();
      d[k] = h;
      numeric.col(k) =
          (boxminus(pre.predict(boxplus(s, d)), s_j) - boxminus(pre.predict(boxplus(s, -d)), s_j)) /
          (2.0 * h);
    }
    SCOPED_TRACE(at_lin_biases ? "at the linearization biases" : "biases moved");
    const double err = (Phi - numeric).cwiseAbs().maxCoeff();
    std::printf("max |Phi - numeric| %.2e (max |Phi| %.2e)\n", err, Phi.cwiseAbs().maxCoeff());
    // At moved biases ∂δθ_j/∂δb_g is J_r(J δb)·J, which Φ takes as J (first order, 1e-3 off
    // here); every other entry is exact.
    Matrix15 off = Phi - numeric;
    const double rotation_by_gyro_bias = off.block<3, 3>(6, 9).cwiseAbs().maxCoeff();
    EXPECT_LT(rotation_by_gyro_bias, at_lin_biases ? 1e-6 : 5e-3);
    off.block<3, 3>(6, 9).setZero();
    EXPECT_LT(off.cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(PredictedCovariance, NoiseOnlyFromAnExactStateIsThePreintegrationCovariance) {
  const Eigen::Vector3d b_g = Eigen::Vector3d::Zero(), b_a = Eigen::Vector3d::Zero();
  const ImuPreintegration pre = turningPreintegration(b_g, b_a);
  const NavState s = someState(b_g, b_a);
  const Matrix15 P = predictedCovariance(Matrix15::Zero(), s, pre);
  const Eigen::Matrix3d R_i = s.q_WI.toRotationMatrix();
  const Matrix9& S = pre.covariance();  // [δθ δv δp]
  EXPECT_LT((P.block<3, 3>(6, 6) - S.block<3, 3>(0, 0)).norm(), 1e-15);
  EXPECT_LT((P.block<3, 3>(3, 3) - R_i * S.block<3, 3>(3, 3) * R_i.transpose()).norm(), 1e-15);
  EXPECT_LT((P.block<3, 3>(0, 3) - R_i * S.block<3, 3>(6, 3) * R_i.transpose()).norm(), 1e-15);
  EXPECT_LT((P.block<3, 3>(0, 6) - R_i * S.block<3, 3>(6, 0)).norm(), 1e-15);
  const double wg = pre.imuOptions().gyro_random_walk;
  EXPECT_NEAR(P(9, 9), wg * wg * pre.deltaTime(), 1e-20);
}

// On a 400 m flight with range features and solve_images keyframes: at every image that is
// not solved and whose window kept the features of the last solve, the reported covariance
// equals newestStateCovariance of that window with the newest state's observations removed
// (so only its IMU link ties it in), computed by the staircase QR from scratch.
TEST(PredictedCovariance, AnUnsolvedImageReportsTheWindowsCovarianceOfItsPrediction) {
  SensorOptions sensors;
  SlidingOptions options = test::testOptions();
  options.lrf_mode = "range_feature";
  options.solve_images = "keyframes";
  SlidingWindowEstimator estimator(options, sensors);
  sim::SimulationStream stream(test::lowFlight(8.0), sensors, 31);
  std::mt19937_64 rng(31);
  test::RunHooks hooks = test::perturbedPriorHooks(rng);
  std::set<uint64_t> features_at_solve;
  int solved = 0, predicted = 0, compared = 0;
  double worst = 0.0;
  hooks.on_frame = [&](const StateEstimate& est, const NavState&, const FrameTracks&) {
    const WindowState& w = SlidingWindowAccess::window(estimator);
    std::set<uint64_t> features;
    for (const auto& [track, f] : w.features) features.insert(track);
    if (estimator.lastFrameDiagnostics().front().second > 0.0) {
      ++solved;
      features_at_solve = features;
      return;
    }
    ++predicted;
    if (features != features_at_solve) return;
    WindowState copy = w;
    copy.frames.rbegin()->second.obs.clear();
    copy.frames.rbegin()->second.range.reset();
    WindowFactorBuilder builder(options, sensors);
    FactorCounts counts;
    const auto factors = builder.build(copy, SlidingWindowAccess::imuLinks(estimator), &counts);
    auto problem = builder.problem(copy, factors);
    const NewestCovariance exact = newestStateCovariance(*problem, copy);
    ASSERT_TRUE(exact.ok) << exact.failure;
    // Entry-wise in units of the exact standard deviations.
    const Eigen::Matrix<double, 15, 1> s = exact.covariance.diagonal().cwiseSqrt().cwiseInverse();
    const Matrix15 d = s.asDiagonal() * (est.covariance - exact.covariance) * s.asDiagonal();
    worst = std::max(worst, d.cwiseAbs().maxCoeff());
    ++compared;
  };
  test::run(stream, estimator, hooks);
  ASSERT_FALSE(estimator.status().diverged()) << estimator.status().reason;
  std::printf("%d images solved, %d predicted, %d compared: worst difference %.2e (in sigmas²)\n",
              solved, predicted, compared, worst);
  EXPECT_GT(predicted, solved);
  EXPECT_GE(compared, 20);
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace sirvio

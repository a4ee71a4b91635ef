#include "backend_sliding/covariance_recovery.h"

#include <ceres/covariance.h>
#include <ceres/crs_matrix.h>
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cstdio>
#include <random>

#include "backend_sliding/estimator_access.h"
#include "backend_sliding/window_factors.h"
#include "test/backend_sliding/sliding_test_support.h"

// The newest state's covariance (the staircase QR of covariance_recovery.cc) against two
// references on windows the smoother left after a run, prior included: Ceres' own
// ceres::Covariance (dense SVD of JᵀJ), and a dense Householder QR of the same column-scaled
// Jacobian, which also holds where JᵀJ is too ill-conditioned for the SVD (12 km).
namespace sirvio {
namespace {

struct RecordedWindow {
  WindowState state;
  ImuLinks links;
  SlidingOptions options;
  // The builder owns the pose manifold and the loss the problem uses: it outlives it.
  std::unique_ptr<WindowFactorBuilder> builder;
  std::vector<WindowFactor> factors;
  std::unique_ptr<ceres::Problem> problem;

  // Builds the window's factors and problem as the smoother does and recovers Σ_newest.
  NewestCovariance recoverNewest() {
    builder = std::make_unique<WindowFactorBuilder>(options, SensorOptions{});
    FactorCounts counts;
    factors = builder->build(state, links, &counts);
    problem = builder->problem(state, factors);
    return newestStateCovariance(*problem, state);
  }
};

RecordedWindow recordWindow(const sim::SimOptions& flight, const std::string& lrf_mode,
                            uint64_t seed) {
  SensorOptions sensors;
  RecordedWindow out;
  out.options = test::testOptions();
  out.options.lrf_mode = lrf_mode;
  SlidingWindowEstimator estimator(out.options, sensors);
  sim::SimulationStream stream(flight, sensors, seed);
  std::mt19937_64 rng(seed);
  test::RunHooks hooks = test::perturbedPriorHooks(rng);
  test::run(stream, estimator, hooks);
  EXPECT_FALSE(estimator.status().diverged()) << estimator.status().reason;
  out.state = SlidingWindowAccess::window(estimator);
  out.links = SlidingWindowAccess::imuLinks(estimator);
  return out;
}

// Σ_newest from a dense Householder QR of the whole column-scaled Jacobian, the newest
// state's columns last (the method before the staircase).
Matrix15 denseQrCovariance(ceres::Problem& problem, WindowState& w) {
  ceres::Problem::EvaluateOptions eo;
  for (auto& [track, f] : w.features) eo.parameter_blocks.push_back(f.block);
  for (auto& [id, f] : w.frames)
    if (id != w.newest().frame) {
      eo.parameter_blocks.push_back(f.pose);
      eo.parameter_blocks.push_back(f.speed_bias);
    }
  eo.parameter_blocks.push_back(w.newest().pose);
  eo.parameter_blocks.push_back(w.newest().speed_bias);
  ceres::CRSMatrix crs;
  EXPECT_TRUE(problem.Evaluate(eo, nullptr, nullptr, nullptr, &crs));
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  const Eigen::VectorXd d = J.colwise().norm().cwiseInverse();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(J * d.asDiagonal());
  const int n = static_cast<int>(J.cols());
  const Matrix15 R_nn =
      qr.matrixQR().block(n - 15, n - 15, 15, 15).triangularView<Eigen::Upper>();
  const Matrix15 R_inv = R_nn.triangularView<Eigen::Upper>().solve(Matrix15::Identity());
  const Eigen::Matrix<double, 15, 1> d_n = d.tail(15);
  return blockToErrorOrder(d_n.asDiagonal() * (R_inv * R_inv.transpose()) * d_n.asDiagonal());
}

// ceres::Covariance of the newest [pose, speed-bias] in their tangent spaces.
Matrix15 ceresCovariance(ceres::Problem& problem, WindowState& w) {
  ceres::Covariance::Options o;
  o.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance covariance(o);
  double* pose = w.newest().pose;
  double* sb = w.newest().speed_bias;
  EXPECT_TRUE(covariance.Compute({{pose, pose}, {pose, sb}, {sb, sb}}, &problem));
  Eigen::Matrix<double, 15, 15, Eigen::RowMajor> P;
  EXPECT_TRUE(covariance.GetCovarianceMatrixInTangentSpace({pose, sb}, P.data()));
  return blockToErrorOrder(P);
}

double relativeDifference(const Matrix15& a, const Matrix15& b) {
  return (a - b).norm() / b.norm();
}

TEST(CovarianceRecovery, MatchesCeresCovarianceAndTheDenseQr) {
  RecordedWindow w = recordWindow(test::lowFlight(8.0), "range_feature", 21);
  ASSERT_TRUE(w.state.prior.has_value());
  ASSERT_GE(w.state.features.size(), 10u);
  const NewestCovariance staircase = w.recoverNewest();
  ASSERT_TRUE(staircase.ok) << staircase.failure;
  const double vs_ceres =
      relativeDifference(staircase.covariance, ceresCovariance(*w.problem, w.state));
  const double vs_dense =
      relativeDifference(staircase.covariance, denseQrCovariance(*w.problem, w.state));
  std::printf("400 m window (%zu states, %zu features): relative difference to ceres::Covariance "
              "%.2e, to the dense QR %.2e\n",
              w.state.frames.size(), w.state.features.size(), vs_ceres, vs_dense);
  EXPECT_LT(vs_ceres, 1e-6);
  EXPECT_LT(vs_dense, 1e-10);
}

// At 12 km the range features' inverse depths are known to 1e-8 /m and the position to
// kilometres: JᵀJ loses the digits, the two QRs keep them.
TEST(CovarianceRecovery, MatchesTheDenseQrAt12Km) {
  RecordedWindow w =
      recordWindow(test::lowFlight(8.0, 12000.0, {50.0, 0.0, 0.0}), "range_feature", 22);
  ASSERT_TRUE(w.state.prior.has_value());
  const NewestCovariance staircase = w.recoverNewest();
  ASSERT_TRUE(staircase.ok) << staircase.failure;
  const double vs_dense =
      relativeDifference(staircase.covariance, denseQrCovariance(*w.problem, w.state));
  std::printf("12 km window (%zu features): relative difference to the dense QR %.2e\n",
              w.state.features.size(), vs_dense);
  EXPECT_LT(vs_dense, 1e-8);
}

// Without its prior the window's position and yaw are free: the newest state has no
// covariance, and the recovery says so instead of inverting round-off.
TEST(CovarianceRecovery, AWindowWithoutItsPriorIsRankDeficient) {
  RecordedWindow w = recordWindow(test::lowFlight(4.0), "range_feature", 23);
  w.state.prior.reset();
  const NewestCovariance c = w.recoverNewest();
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.failure.find("not positive definite"), std::string::npos) << c.failure;
}

}  // namespace
}  // namespace sirvio

// ns per evaluation of the factors/ models (residual + analytic Jacobians) and per IMU
// preintegration step. Run: build-*/bench/factors_bench
#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include "core/so3.h"
#include "factors/imu_factor.h"
#include "factors/imu_preintegration.h"
#include "factors/marginalization_prior.h"
#include "factors/pose_manifold.h"

namespace sirvio {
namespace {

// 0.1 s of 200 Hz samples of a tumbling descent (20 samples, a keyframe interval at 10 Hz).
std::shared_ptr<ImuPreintegration> makePreintegration() {
  auto pre = std::make_shared<ImuPreintegration>(SensorOptions(), Eigen::Vector3d(1e-3, 0, 0),
                                                 Eigen::Vector3d(0, 0.01, 0));
  for (int k = 0; k < 20; ++k)
    pre->integrate(Eigen::Vector3d(0.1, -0.2, 0.05 * k), Eigen::Vector3d(0.2, 0.1, 3.721), 0.005);
  return pre;
}

void BM_ImuPreintegrationStep(benchmark::State& state) {
  ImuPreintegration pre(SensorOptions(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const Eigen::Vector3d w(0.1, -0.2, 0.3), a(0.2, 0.1, 3.721);
  int n = 0;
  for (auto _ : state) {
    pre.integrate(w, a, 0.005);
    // Restart now and then so the stored samples stay a keyframe interval long.
    if (++n == 200) {
      state.PauseTiming();
      pre = ImuPreintegration(SensorOptions(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
      n = 0;
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_ImuPreintegrationStep);

void BM_ImuResidualAndJacobians(benchmark::State& state) {
  const auto pre = makePreintegration();
  NavState si, sj;
  si.q_WI = so3::ExpQuaternion(Eigen::Vector3d(0.1, 0.2, 0.3));
  si.v_WI = Eigen::Vector3d(1, 2, -56);
  sj = si;
  sj.p_WI = Eigen::Vector3d(0.1, 0.2, -5.6);
  Matrix15x6 Jpi, Jpj;
  Matrix15x9 Jsi, Jsj;
  for (auto _ : state) {
    Vector15 r = imuResidual(*pre, si, sj, &Jpi, &Jsi, &Jpj, &Jsj);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(Jpi);
  }
}
BENCHMARK(BM_ImuResidualAndJacobians);

// The Ceres cost: whitening and the ambient (15×7) Jacobians included.
void BM_ImuCostFunctionEvaluate(benchmark::State& state) {
  const ImuCostFunction cost(makePreintegration());
  double pose_i[7] = {0, 0, 0, 0, 0, 0, 1}, sb_i[9] = {1, 2, -56, 0, 0, 0, 0, 0, 0};
  double pose_j[7] = {0.1, 0.2, -5.6, 0.01, 0, 0, 1}, sb_j[9] = {1, 2, -56, 0, 0, 0, 0, 0, 0};
  const double* params[4] = {pose_i, sb_i, pose_j, sb_j};
  double r[15], j0[15 * 7], j1[15 * 9], j2[15 * 7], j3[15 * 9];
  double* jac[4] = {j0, j1, j2, j3};
  for (auto _ : state) {
    cost.Evaluate(params, r, jac);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(j0);
  }
}
BENCHMARK(BM_ImuCostFunctionEvaluate);

// A prior over the 15-dim state of one keyframe (pose + speed-bias), as after marginalizing
// the oldest keyframe of a window.
void BM_MarginalizationPriorEvaluate(benchmark::State& state) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd A(30, 30);
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j) A(i, j) = n(rng);
  Eigen::VectorXd pose_lin(7), sb_lin = Eigen::VectorXd::Zero(9), m_lin = Eigen::VectorXd::Zero(15);
  pose_lin << 0, 0, 0, 0, 0, 0, 1;
  auto prior = std::make_shared<MarginalizationPrior>(
      std::vector<PriorBlock>{PriorBlock::euclidean(15), PriorBlock::pose(),
                              PriorBlock::euclidean(9)},
      std::vector<bool>{true, false, false},
      std::vector<Eigen::VectorXd>{m_lin, pose_lin, sb_lin}, A.transpose() * A,
      A.transpose() * Eigen::VectorXd::Ones(30));
  const MarginalizationPriorCost cost(prior);
  double pose[7] = {0.1, 0, 0, 0.01, 0, 0, 1}, sb[9] = {0.1, 0, 0, 0, 0, 0, 0, 0, 0};
  const double* params[2] = {pose, sb};
  double r[15], j0[15 * 7], j1[15 * 9];
  double* jac[2] = {j0, j1};
  for (auto _ : state) {
    cost.Evaluate(params, r, jac);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_MarginalizationPriorEvaluate);

void BM_PoseManifoldPlus(benchmark::State& state) {
  const PoseManifold m;
  const double x[7] = {1, 2, 3, 0.1, 0.2, 0.3, 0.927};
  const double d[6] = {0.1, 0.1, 0.1, 0.01, 0.02, 0.03};
  double y[7];
  for (auto _ : state) {
    m.Plus(x, d, y);
    benchmark::DoNotOptimize(y);
  }
}
BENCHMARK(BM_PoseManifoldPlus);

}  // namespace
}  // namespace sirvio

BENCHMARK_MAIN();

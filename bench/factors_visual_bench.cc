// ns per residual + Jacobian evaluation of the visual models of factors/: anchored
// inverse-depth reprojection, range feature, range facet, and their Ceres wrappers. The
// geometry is a descent frame at 2 km (the numbers do not depend on it: no branch does).
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "core/so3.h"
#include "factors/pose_manifold.h"
#include "factors/range_facet_factor.h"
#include "factors/range_feature_factor.h"
#include "factors/reprojection_factor.h"

namespace sirvio {
namespace {

Eigen::Isometry3d makePose(const Eigen::Vector3d& rotvec, const Eigen::Vector3d& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = so3::Exp(rotvec);
  T.translation() = p;
  return T;
}

struct Scene {
  Eigen::Isometry3d T_IC = makePose(Eigen::Vector3d(M_PI, 0.0, 0.0) + Eigen::Vector3d(0.01, 0.02, 0.0),
                                    Eigen::Vector3d(0.1, -0.05, 0.2));
  Eigen::Isometry3d T_WIa = makePose(Eigen::Vector3d(0.02, -0.01, 0.3), Eigen::Vector3d(10, 20, 2000));
  Eigen::Isometry3d T_WIj = makePose(Eigen::Vector3d(0.03, 0.01, 0.31), Eigen::Vector3d(40, 5, 1800));
  LrfBeam beam = LrfBeam(makePose(Eigen::Vector3d(0.01, -0.02, 0.0),
                                                 Eigen::Vector3d(0.05, 0.0, 0.0)));
  InverseDepthFeature f{0.2, -0.3, 1.0 / 2100.0};
  Eigen::Vector2d z{0.21, -0.33};
  std::array<FacetVertex, 3> vertices;

  Scene() {
    const std::array<Eigen::Vector3d, 3> P = {Eigen::Vector3d(-300, -200, 0),
                                              Eigen::Vector3d(350, -150, 20),
                                              Eigen::Vector3d(0, 400, -10)};
    const std::array<Eigen::Isometry3d, 3> anchors = {T_WIa, T_WIj, T_WIa};
    for (int i = 0; i < 3; ++i) {
      vertices[i].T_WIa = anchors[i];
      vertices[i].feature = featureFromWorldPoint(P[i], anchors[i], T_IC);
    }
  }
};

void BM_ReprojectionResidual(benchmark::State& state) {
  const Scene s;
  Eigen::Vector2d r;
  for (auto _ : state) {
    benchmark::DoNotOptimize(reprojectionResidual(s.z, s.f, s.T_WIa, s.T_WIj, s.T_IC, &r));
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_ReprojectionResidual);

void BM_ReprojectionResidualAndJacobians(benchmark::State& state) {
  const Scene s;
  Eigen::Vector2d r;
  Matrix26 J_a, J_j;
  Matrix23 J_f;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        reprojectionResidual(s.z, s.f, s.T_WIa, s.T_WIj, s.T_IC, &r, &J_a, &J_j, &J_f));
    benchmark::DoNotOptimize(J_a.data());
    benchmark::DoNotOptimize(J_j.data());
    benchmark::DoNotOptimize(J_f.data());
  }
}
BENCHMARK(BM_ReprojectionResidualAndJacobians);

void BM_ReprojectionWithExtrinsicsJacobian(benchmark::State& state) {
  const Scene s;
  Eigen::Vector2d r;
  Matrix26 J_a, J_j, J_x;
  Matrix23 J_f;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        reprojectionResidual(s.z, s.f, s.T_WIa, s.T_WIj, s.T_IC, &r, &J_a, &J_j, &J_f, &J_x));
    benchmark::DoNotOptimize(J_x.data());
  }
}
BENCHMARK(BM_ReprojectionWithExtrinsicsJacobian);

// Pose blocks of the Ceres wrappers.
std::vector<double> block(const Eigen::Isometry3d& T) {
  std::vector<double> x(7);
  setPose(T.translation(), so3::toQuaternion(T.linear()), x.data());
  return x;
}

void BM_ReprojectionCeresEvaluate(benchmark::State& state) {
  const Scene s;
  const ReprojectionCostFunction cost(s.z, 1.0 / 320.0, s.T_IC);
  std::vector<double> a = block(s.T_WIa), j = block(s.T_WIj);
  double feature[3] = {s.f.alpha, s.f.beta, s.f.rho};
  const double* params[] = {a.data(), j.data(), feature};
  double residuals[2], J_a[14], J_j[14], J_f[6];
  double* jacobians[] = {J_a, J_j, J_f};
  for (auto _ : state) {
    benchmark::DoNotOptimize(cost.Evaluate(params, residuals, jacobians));
    benchmark::DoNotOptimize(J_a);
  }
}
BENCHMARK(BM_ReprojectionCeresEvaluate);

void BM_RangeFeatureResidualAndJacobian(benchmark::State& state) {
  const Scene s;
  double r;
  Eigen::RowVector3d J;
  for (auto _ : state) {
    benchmark::DoNotOptimize(rangeFeatureResidual(2100.0, s.f, s.beam, &r, &J));
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_RangeFeatureResidualAndJacobian);

void BM_RangeFeatureInit(benchmark::State& state) {
  const Scene s;
  for (auto _ : state) {
    RangeFeatureInit init = initRangeFeature(2100.0, 1.0, s.beam, 1.0 / 320.0);
    benchmark::DoNotOptimize(init.covariance.data());
  }
}
BENCHMARK(BM_RangeFeatureInit);

void BM_RangeFacetResidual(benchmark::State& state) {
  const Scene s;
  double r;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        rangeFacetResidual(1900.0, s.T_WIj, s.vertices, s.T_IC, s.beam, &r));
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_RangeFacetResidual);

void BM_RangeFacetResidualAndJacobians(benchmark::State& state) {
  const Scene s;
  double r;
  RangeFacetJacobians J;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        rangeFacetResidual(1900.0, s.T_WIj, s.vertices, s.T_IC, s.beam, &r, &J));
    benchmark::DoNotOptimize(J.observer.data());
  }
}
BENCHMARK(BM_RangeFacetResidualAndJacobians);

void BM_RangeFacetCeresEvaluate(benchmark::State& state) {
  const Scene s;
  // Observer j, anchors a, j, a: two pose blocks.
  const RangeFacetBlocks blocks = rangeFacetBlocks(PoseId{1}, {PoseId{0}, PoseId{1}, PoseId{0}});
  const RangeFacetCostFunction cost(1900.0, 1.0, s.T_IC, s.beam, blocks);
  std::vector<double> j = block(s.T_WIj), a = block(s.T_WIa);
  std::array<std::array<double, 3>, 3> f;
  for (int i = 0; i < 3; ++i) {
    f[i] = {s.vertices[i].feature.alpha, s.vertices[i].feature.beta, s.vertices[i].feature.rho};
  }
  const double* params[] = {j.data(), a.data(), f[0].data(), f[1].data(), f[2].data()};
  double residual, J_j[7], J_a[7], J_f0[3], J_f1[3], J_f2[3];
  double* jacobians[] = {J_j, J_a, J_f0, J_f1, J_f2};
  for (auto _ : state) {
    benchmark::DoNotOptimize(cost.Evaluate(params, &residual, jacobians));
    benchmark::DoNotOptimize(J_j);
  }
}
BENCHMARK(BM_RangeFacetCeresEvaluate);

}  // namespace
}  // namespace sirvio

BENCHMARK_MAIN();

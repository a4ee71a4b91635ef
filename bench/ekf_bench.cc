// backend_ekf hot paths (issue 9 targets: ≤ 5 µs per IMU propagation step, ≤ 1 ms per image
// update with 15 SLAM features and a 10-clone window, one core).
#include <benchmark/benchmark.h>

#include <random>

#include "backend_ekf/clone_window.h"
#include "backend_ekf/ekf_state.h"
#include "backend_ekf/imu_propagator.h"
#include "backend_ekf/slam_update.h"
#include "core/so3.h"

namespace sirvio {
namespace {

const Eigen::Vector3d kGravity(0.0, 0.0, -3.721);
constexpr int64_t kFrameNs = 100000000;

// A nadir camera at 2000 m flying at 50 m/s: 10 clones 0.1 s apart, 15 ground features
// anchored at the oldest clone, and their observations in the newest one.
struct Scene {
  EkfState state;
  std::vector<Observation> obs;
  Eigen::Isometry3d T_IC = Eigen::Isometry3d::Identity();
  ImuSample sample;

  Scene() {
    NavState x;
    x.p_WI = Eigen::Vector3d(0.0, 0.0, 2000.0);
    x.v_WI = Eigen::Vector3d(50.0, 0.0, 0.0);
    x.q_WI = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
    Matrix15 P = Matrix15::Identity() * 1e-2;
    state.reset(x, P);
    sample.accel = x.q_WI.inverse() * (-kGravity);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-1500.0, 1500.0);
    std::normal_distribution<double> n01;
    for (int k = 0; k < 10; ++k) {
      for (int i = 0; i < 20; ++i) {
        const ImuStep s = propagateImu(state.imu(), sample, 0.005, kGravity, ImuOptions{});
        state.propagate(s.state, s.Phi, s.Qd);
      }
      state.addClone((k + 1) * kFrameNs);
      if (k == 0) {
        for (int i = 0; i < 15; ++i) {
          const Eigen::Vector3d p_W(u(rng), u(rng), 0.0);
          FeatureBlock f;
          f.track_id = i;
          f.anchor_ns = kFrameNs;
          f.f = featureFromWorldPoint(p_W, state.clone(kFrameNs)->T_WI, T_IC);
          state.addFeature(f, Eigen::MatrixXd::Zero(3, state.dim()),
                           Eigen::Vector3d(1e-6, 1e-6, 1e-9).asDiagonal());
        }
      }
    }
    const Eigen::Isometry3d T_WC = state.clones().rbegin()->second.T_WI * T_IC;
    for (const auto& [id, f] : state.features()) {
      const Eigen::Vector3d p_C =
          T_WC.inverse() * featureWorldPoint(f.f, state.clone(f.anchor_ns)->T_WI, T_IC);
      Observation o;
      o.track_id = id;
      o.uv = p_C.head<2>() / p_C.z() + Eigen::Vector2d(n01(rng), n01(rng)) * 1.0 / 320.0;
      o.track_length = 20;
      obs.push_back(o);
    }
  }
};

void BM_ImuPropagationStep(benchmark::State& st) {
  Scene scene;
  EkfState state = scene.state;
  for (auto _ : st) {
    const ImuStep s = propagateImu(state.imu(), scene.sample, 0.005, kGravity, ImuOptions{});
    state.propagate(s.state, s.Phi, s.Qd);
    benchmark::DoNotOptimize(state.imu().p_WI);
  }
  // The cross-covariances of the 20 steps of a frame are applied once, at the next image.
  st.counters["dim"] = state.dim();
}
BENCHMARK(BM_ImuPropagationStep)->Unit(benchmark::kMicrosecond);

// One image: clone, stacked SLAM update of 15 features, health check, window trim.
void BM_ImageUpdate(benchmark::State& st) {
  Scene scene;
  const double sigma = 1.0 / 320.0;
  for (auto _ : st) {
    st.PauseTiming();
    EkfState state = scene.state;
    for (int i = 0; i < 20; ++i) {
      const ImuStep s = propagateImu(state.imu(), scene.sample, 0.005, kGravity, ImuOptions{});
      state.propagate(s.state, s.Phi, s.Qd);
    }
    st.ResumeTiming();
    state.addClone(11 * kFrameNs);
    const SlamUpdateResult r =
        slamUpdate(&state, scene.obs, 11 * kFrameNs, scene.T_IC, sigma, 5.99, 1);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(state.healthProblem());
    trimWindow(&state, 10, scene.T_IC);
  }
}
BENCHMARK(BM_ImageUpdate)->Unit(benchmark::kMillisecond);

// The update alone (no clone, health check or trim).
void BM_SlamUpdateOnly(benchmark::State& st) {
  Scene scene;
  for (auto _ : st) {
    st.PauseTiming();
    EkfState state = scene.state;
    st.ResumeTiming();
    const SlamUpdateResult r =
        slamUpdate(&state, scene.obs, 10 * kFrameNs, scene.T_IC, 1.0 / 320.0, 5.99, 1);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_SlamUpdateOnly)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sirvio

BENCHMARK_MAIN();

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

// Observations of every feature in the newest clone (true projection plus a fixed offset).
std::vector<Observation> observe(const EkfState& state, const Eigen::Isometry3d& T_IC,
                                 std::mt19937_64* rng) {
  std::normal_distribution<double> n01;
  std::vector<Observation> obs;
  const Eigen::Isometry3d T_CW = (state.clones().rbegin()->second.T_WI * T_IC).inverse();
  for (const auto& [id, f] : state.features()) {
    const Eigen::Vector3d p_C =
        T_CW * featureWorldPoint(f.f, state.clone(f.anchor_ns)->T_WI, T_IC);
    Observation o;
    o.track_id = id;
    o.uv = p_C.head<2>() / p_C.z() + Eigen::Vector2d(n01(*rng), n01(*rng)) / 320.0;
    o.track_length = 20;
    obs.push_back(o);
  }
  return obs;
}

// One image in steady state (15 features, 10 clones before the new one): the cross-covariance
// flush of the frame's propagation, the clone, the stacked SLAM update of 15 features, the
// health check and the window trim with its re-anchoring. The 20 IMU steps between images are
// excluded (BM_ImuPropagationStep). No copies, no paused timers: the state runs on.
void BM_ImageUpdate(benchmark::State& st) {
  Scene scene;
  EkfState& state = scene.state;
  std::mt19937_64 rng(2);
  int64_t ns = 10 * kFrameNs;
  int rebuilds = 0;
  for (auto _ : st) {
    st.PauseTiming();
    // The scene flies on at 50 m/s; once features leave the state (dropped when they cannot
    // move to a new anchor), start it again so every timed image has 15 features.
    if (state.features().size() < 15) {
      scene = Scene();
      ns = 10 * kFrameNs;
      ++rebuilds;
    }
    for (int i = 0; i < 20; ++i) {
      const ImuStep s = propagateImu(state.imu(), scene.sample, 0.005, kGravity, ImuOptions{});
      state.propagate(s.state, s.Phi, s.Qd);
    }
    st.ResumeTiming();
    ns += kFrameNs;
    state.addClone(ns);
    const std::vector<Observation> obs = observe(state, scene.T_IC, &rng);
    const SlamUpdateResult r = slamUpdate(&state, obs, ns, scene.T_IC, 1.0 / 320.0, 5.99, 1);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(state.healthProblem());
    trimWindow(&state, 10, scene.T_IC);
  }
  st.counters["dim"] = state.dim();
  st.counters["rebuilds"] = rebuilds;
}
BENCHMARK(BM_ImageUpdate)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sirvio

BENCHMARK_MAIN();

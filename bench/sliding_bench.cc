// ms per keyframe of the sliding-window smoother (solve + marginalization + covariance, and
// the facet gate in facet mode) on a feature-level flight 400 m over flat ground, for K = 10
// and the EKF's budget of 15 features and a larger one of 50. Each benchmark runs the whole
// 20 s flight; the counters are means over the keyframes after the first 5 s (the window
// full): the estimator's own wall-clock figures (solve, marginalization, covariance, gate)
// and the CPU time of the whole addFrame call on a keyframe.
#include <benchmark/benchmark.h>

#include <time.h>

#include <string>
#include <vector>

#include "backend_sliding/sliding_window_estimator.h"
#include "sim/simulation.h"

namespace {

using namespace sirvio;

sim::SimOptions flight() {
  sim::SimOptions o;
  o.mode = "features";
  o.duration = 20.0;
  o.terrain.type = "flat";
  o.trajectory.type = "horizontal";
  o.trajectory.start_altitude = 400.0;
  o.trajectory.start_xy = Eigen::Vector2d(-200.0, 100.0);
  o.trajectory.velocity = Eigen::Vector3d(20.0, 6.0, -2.0);
  o.trajectory.duration = 21.0;
  o.features.num_features = 120;
  return o;
}

// CPU time of this thread: the machine is shared, so wall-clock ms overstate the cost.
double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double valueOf(const FrameDiagnostics& d, const std::string& name) {
  for (const auto& [n, v] : d)
    if (n == name) return v;
  return 0.0;
}

// Runs the flight once per iteration and sets the per-keyframe counters.
void runFlight(const SlidingOptions& options, benchmark::State& state) {
  SensorOptions sensors;
  double solve = 0, marg = 0, cov = 0, gate = 0, cpu = 0;
  int keyframes = 0;
  for (auto _ : state) {
    SlidingWindowEstimator estimator(options, sensors);
    sim::SimulationStream stream(flight(), sensors, 7);
    sim::SimEvent e;
    bool initialized = false;
    while (stream.next(&e)) {
      if (e.kind == sim::SimEvent::Kind::kImu) {
        if (!initialized) {
          Matrix15 P = Matrix15::Identity() * 1e-2;
          estimator.initialize(InitialState(e.truth, P));
          initialized = true;
        }
        estimator.addImu(e.imu);
      } else if (e.kind == sim::SimEvent::Kind::kTracks) {
        const double cpu0 = threadCpuMs();
        estimator.addFrame(e.tracks);
        const double cpu_ms = threadCpuMs() - cpu0;
        const FrameDiagnostics d = estimator.lastFrameDiagnostics();
        if (e.tracks.t < 5.0 || valueOf(d, "keyframe") == 0.0) continue;
        cpu += cpu_ms;
        solve += valueOf(d, "solve_ms");
        marg += valueOf(d, "marginalization_ms");
        cov += valueOf(d, "covariance_ms");
        gate += valueOf(d, "facet_gate_ms");
        ++keyframes;
      }
    }
    if (estimator.status().diverged()) state.SkipWithError(estimator.status().reason.c_str());
  }
  state.counters["keyframes"] = keyframes;
  state.counters["solve_ms"] = solve / keyframes;
  state.counters["marg_ms"] = marg / keyframes;
  state.counters["cov_ms"] = cov / keyframes;
  state.counters["gate_ms"] = gate / keyframes;
  state.counters["ms_per_keyframe"] = (solve + marg + cov + gate) / keyframes;
  state.counters["cpu_ms_per_keyframe"] = cpu / keyframes;
}

void BM_SlidingKeyframe(benchmark::State& state) {
  SlidingOptions options;
  options.window_size = static_cast<int>(state.range(0));
  options.max_features = static_cast<int>(state.range(1));
  const char* solvers[] = {"sparse_normal_cholesky", "sparse_schur", "dense_schur"};
  options.linear_solver = solvers[state.range(2)];
  runFlight(options, state);
}

// The range-facet mode at the defaults (K = 10, 15 features, dense Schur), with its χ² gate
// (Arg 1) and without (Arg 0): the gate's QR of the window at every new reading.
void BM_SlidingFacetKeyframe(benchmark::State& state) {
  SlidingOptions options;
  options.lrf_mode = "facet";
  options.facet_chi2_probability = state.range(0) ? 0.95 : 1.0;
  runFlight(options, state);
}
BENCHMARK(BM_SlidingFacetKeyframe)->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1);

// Range features at the defaults, whose tracked features keep their blocks when their anchor
// leaves (Arg 1, keep_tracked_features auto), against retiring them with it (Arg 0, off, with
// first-estimate Jacobians): the price of the longer tracks and of their blocks in the prior.
void BM_SlidingKeptFeaturesKeyframe(benchmark::State& state) {
  SlidingOptions options;
  options.lrf_mode = "range_feature";
  if (state.range(0) == 0) options.keep_tracked_features = "off";
  runFlight(options, state);
}
BENCHMARK(BM_SlidingKeptFeaturesKeyframe)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

// Args: window K, max features, linear solver (0 sparse normal Cholesky, 1 sparse Schur,
// 2 dense Schur).
BENCHMARK(BM_SlidingKeyframe)
    ->Args({10, 15, 0})
    ->Args({10, 15, 1})
    ->Args({10, 15, 2})
    ->Args({15, 15, 1})
    ->Args({15, 15, 2})
    ->Args({10, 50, 0})
    ->Args({10, 50, 1})
    ->Args({10, 50, 2})
    ->Args({15, 50, 2})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();

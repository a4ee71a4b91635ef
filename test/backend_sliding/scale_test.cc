#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>

#include "backend_sliding/sliding_window_estimator.h"
#include "core/config.h"
#include "test/backend_sliding/sliding_test_support.h"

// The paper's scale-observability test (config/scale_test.yaml): level flight at 12000 m and
// 50 m/s over flat ground, constant velocity, so that the IMU sees only gravity and scale is
// unobservable from camera and IMU alone. The prior starts with a 20% scale error: altitude
// and velocity 1.2× the truth.
namespace sirvio {
namespace {

struct ScaleRun {
  std::map<int, double> v_error;  // |δv| averaged over each whole second, m/s
  double initial_v_error = 0.0;
  bool diverged = false;
};

ScaleRun runScaleTest(const std::string& lrf_mode, uint64_t seed, double duration,
                      double hide_range_features_until = 0.0,
                      const std::function<void(SlidingOptions*)>& tweak = nullptr) {
  const ConfigFile config =
      ConfigFile::load(std::string(SIRVIO_SOURCE_DIR) + "/config/scale_test.yaml");
  sim::SimOptions sim_options;
  SensorOptions sensors;
  config.read("sim", sim_options);
  config.read("sensors", sensors);
  sim_options.mode = "features";
  sim_options.duration = duration;
  // Hidden range features would stay alive and block new ones (at most 3 alive): with the
  // hiding, the simulator creates one every second regardless.
  if (hide_range_features_until > 0.0) sim_options.features.max_range_features = 0;
  SlidingOptions options;
  options.lrf_mode = lrf_mode;
  // At 12 km and 50 m/s the image moves 1.3 px/s: keyframes 2 s apart give the window 27 px
  // of parallax, and the larger feature budget (40) the information to hold the scale
  // against the attitude-driven velocity drift (docs/sliding_window.md, "Limits").
  options.keyframe_max_interval = 2.0;
  options.max_features = 40;
  if (tweak) tweak(&options);
  if (const char* seed_env = std::getenv("SLIDING_SEED")) seed = std::strtoull(seed_env, nullptr, 10);
  SlidingWindowEstimator estimator(options, sensors);
  sim::SimulationStream stream(sim_options, sensors, seed);

  ScaleRun out;
  std::map<int, std::pair<double, int>> sums;
  test::RunHooks hooks;
  Matrix15 P = Matrix15::Zero();
  P.diagonal() << 2400.0 * 2400.0 * Eigen::Vector3d::Ones(), 100.0 * Eigen::Vector3d::Ones(),
      1e-4 * Eigen::Vector3d::Ones(), 1e-6 * Eigen::Vector3d::Ones(),
      1e-4 * Eigen::Vector3d::Ones();
  hooks.prior_covariance = P;
  hooks.make_prior = [&](const NavState& truth) {
    NavState s = truth;
    s.p_WI.z() *= 1.2;  // flat ground at z = 0: 20% altitude error
    s.v_WI *= 1.2;
    out.initial_v_error = (s.v_WI - truth.v_WI).norm();
    return s;
  };
  hooks.on_frame = [&](const StateEstimate& est, const NavState& truth, const FrameTracks& f) {
    auto& [sum, n] = sums[static_cast<int>(f.t)];
    sum += (est.state.v_WI - truth.v_WI).norm();
    ++n;
    if (std::getenv("SLIDING_DEBUG") && n == 1 && static_cast<int>(f.t) % 5 == 0) {
      const Eigen::Vector3d dv = est.state.v_WI - truth.v_WI, dp = est.state.p_WI - truth.p_WI;
      std::printf("t %.0f dv %.2f %.2f %.2f dp %.0f %.0f %.0f sig_v %.2f\n", f.t, dv.x(), dv.y(),
                  dv.z(), dp.x(), dp.y(), dp.z(), std::sqrt(est.covariance(3, 3)));
    }
  };
  if (hide_range_features_until > 0.0)
    hooks.filter = [=](FrameTracks* f) {
      if (f->t >= hide_range_features_until) return;
      std::vector<Observation> kept;
      for (const Observation& o : f->obs)
        if (!o.is_range_feature) kept.push_back(o);
      f->obs = kept;
    };
  test::run(stream, estimator, hooks);
  out.diverged = estimator.status().diverged();
  for (const auto& [s, v] : sums) out.v_error[s] = v.first / v.second;
  std::printf("%s seed %llu hide %.0f s:", lrf_mode.c_str(),
              static_cast<unsigned long long>(seed), hide_range_features_until);
  for (const auto& [s, e] : out.v_error)
    if (s % 5 == 0) std::printf(" %d:%.2f", s, e);
  std::printf("\n");
  return out;
}

// The first whole second whose mean velocity error is below `bound` (-1: none).
int firstBelow(const ScaleRun& run, double bound) {
  for (const auto& [s, e] : run.v_error)
    if (e < bound) return s;
  return -1;
}

double meanError(const ScaleRun& run, int from, int to) {
  double sum = 0.0;
  int n = 0;
  for (const auto& [s, e] : run.v_error)
    if (s >= from && s < to) sum += e, ++n;
  return n > 0 ? sum / n : NAN;
}

TEST(SlidingScaleTest, RangeFeaturesRecoverTheScaleWithin60s) {
  const ScaleRun run = runScaleTest("range_feature", 1, 70.0);
  ASSERT_FALSE(run.diverged);
  const int first = firstBelow(run, 0.1 * run.initial_v_error);
  EXPECT_GE(first, 0);
  EXPECT_LE(first, 60);
  // And it stays near: the mean over 40-60 s is below 15% of the initial error.
  EXPECT_LT(meanError(run, 40, 60), 0.15 * run.initial_v_error);
}

TEST(SlidingScaleTest, WithoutTheLrfTheScaleErrorStays) {
  const ScaleRun run = runScaleTest("none", 1, 70.0);
  ASSERT_FALSE(run.diverged);
  // Constant velocity: nothing observes scale; the error stays near its initial 10 m/s.
  for (const auto& [s, e] : run.v_error)
    if (s >= 10) {
      EXPECT_GT(e, 0.5 * run.initial_v_error) << "at " << s << " s";
    }
}

TEST(SlidingScaleTest, MarginalizationPriorDoesNotLockTheWrongScale) {
  // Range features are hidden for the first 30 s: by then every state of the window has
  // been marginalized into the prior several times over, at the wrong scale. Once range
  // features act, the velocity error must still fall below 10% within 60 s: the prior
  // carries no false scale information (DM-VIO's failure mode).
  const ScaleRun run = runScaleTest("range_feature", 1, 100.0, 30.0);
  ASSERT_FALSE(run.diverged);
  EXPECT_GT(meanError(run, 20, 30), 0.5 * run.initial_v_error);
  const int first = firstBelow(run, 0.1 * run.initial_v_error);
  EXPECT_GE(first, 30);
  EXPECT_LE(first, 90);
  EXPECT_LT(meanError(run, 70, 90), 0.15 * run.initial_v_error);
}

}  // namespace
}  // namespace sirvio

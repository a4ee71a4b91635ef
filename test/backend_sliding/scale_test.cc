#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>

#include "backend_sliding/sliding_window_estimator.h"
#include "backend_sliding/estimator_access.h"
#include "core/config.h"
#include "test/backend_sliding/sliding_test_support.h"

// The paper's scale-observability test (config/scale_test.yaml): level flight at 12000 m and
// 50 m/s over flat ground, constant velocity, so that the IMU sees only gravity and scale is
// unobservable from camera and IMU alone. The prior starts with a 20% scale error: altitude
// and velocity 1.2× the truth.
namespace sirvio {
namespace {

struct ScaleRun {
  double prior_scale_sigma = 0.0;  // σ of a relative scale change under the final prior
  double prior_yaw_sigma = 0.0;    // σ of a global yaw under the final prior
  std::map<int, double> v_error;   // |δv| averaged over each whole second, m/s
  std::map<int, double> vx_error;  // |δv_x| (along the flight, the paper's metric), m/s
  double initial_v_error = 0.0;
  bool diverged = false;
};

// The information the window's marginalization prior holds on scale: along the tangent
// direction of a relative scale change ε of the window (δp_i = ε (p_i − p_0), δv_i = ε v_i,
// δρ_f = −ε ρ_f for the features the prior touches, nothing else), σ_ε = 1 / ‖J d‖. A prior
// that had locked in the wrong scale (DM-VIO) would show a small σ_ε without any range
// information.
double priorScaleSigma(const WindowState& w) {
  if (!w.prior) return INFINITY;
  const MarginalizationPrior& prior = *w.prior->prior;
  Eigen::VectorXd d = Eigen::VectorXd::Zero(prior.tangentSize());
  const Eigen::Vector3d p0 = w.frames.begin()->second.navState().p_WI;
  int offset = 0;
  for (size_t k = 0; k < w.prior->blocks.size(); ++k) {
    const BlockRef& b = w.prior->blocks[k];
    if (b.kind == BlockRef::Kind::kPose)
      d.segment<3>(offset) = w.frames.at(b.id).navState().p_WI - p0;
    else if (b.kind == BlockRef::Kind::kSpeedBias)
      d.segment<3>(offset) = w.frames.at(b.id).navState().v_WI;
    else  // a feature: the point in its anchor camera scales with the window, ρ by 1/(1+ε)
      d[offset + 2] = -w.features.at(b.id).block[2];
    offset += b.priorBlock().tangentSize();
  }
  return 1.0 / (prior.jacobian() * d).norm();
}

// `reveal_at` > 0: DM-VIO's scenario, range features hidden (given as ordinary tracks) until
// then, with no cap on the simulator's live range features so that new ones keep coming.
// The same for a global yaw ψ about the vertical through p_0, VIO's other gauge: δθ_i = ψ
// R_iᵀ e_z (right perturbation), δp_i = ψ e_z × (p_i − p_0), δv_i = ψ e_z × v_i.
double priorYawSigma(const WindowState& w) {
  if (!w.prior) return INFINITY;
  const MarginalizationPrior& prior = *w.prior->prior;
  Eigen::VectorXd d = Eigen::VectorXd::Zero(prior.tangentSize());
  const Eigen::Vector3d p0 = w.frames.begin()->second.navState().p_WI;
  const Eigen::Vector3d e_z = Eigen::Vector3d::UnitZ();
  int offset = 0;
  for (size_t k = 0; k < w.prior->blocks.size(); ++k) {
    const BlockRef& b = w.prior->blocks[k];
    if (b.kind == BlockRef::Kind::kPose) {
      const NavState s = w.frames.at(b.id).navState();
      d.segment<3>(offset) = e_z.cross(s.p_WI - p0);
      d.segment<3>(offset + 3) = s.q_WI.toRotationMatrix().transpose() * e_z;
    } else if (b.kind == BlockRef::Kind::kSpeedBias) {
      d.segment<3>(offset) = e_z.cross(w.frames.at(b.id).navState().v_WI);
    }
    offset += b.priorBlock().tangentSize();
  }
  return 1.0 / (prior.jacobian() * d).norm();
}

ScaleRun runScaleTest(const std::string& lrf_mode, uint64_t seed, double duration,
                      double reveal_at = 0.0, bool noise_free = false,
                      bool move_anchors = false) {
  // noise_free: no IMU, LRF or pixel noise and a prior at the truth (no 20% error);
  // move_anchors: keep_tracked_features on.
  const ConfigFile config =
      ConfigFile::load(std::string(SIRVIO_SOURCE_DIR) + "/config/scale_test.yaml");
  sim::SimOptions sim_options;
  SensorOptions sensors;
  config.read("sim", sim_options);
  config.read("sensors", sensors);
  sim_options.mode = "features";
  sim_options.duration = duration;
  if (reveal_at > 0.0) sim_options.features.max_range_features = 0;
  if (noise_free) sim_options = test::noiseFree(sim_options);
  SlidingOptions options = test::testOptions();
  options.lrf_mode = lrf_mode;
  // Before a reveal the range features must be the only scale source: the LRF-plane depth
  // priors of the ordinary features measure it too (10-30 s error 3.0 m/s with them, against
  // more than 5 without).
  if (reveal_at > 0.0) options.depth_prior = false;
  // The larger feature budget (40) gives the window the information to hold the scale
  // against the attitude-driven velocity drift (docs/sliding_window.md, "Limits").
  // Measuring knobs, without editing: SLIDING_SCALE_DEFAULTS=1 keeps the default feature
  // budget (15), SLIDING_SCALE_KEEP=1 moves the anchors of tracked features
  // (keep_tracked_features on; 0: off; unset: auto, on with range features), a seed no test
  // uses can be tried with SLIDING_SCALE_SEED=2, SLIDING_SCALE_KF_INTERVAL=4 sets
  // keyframe_max_interval, SLIDING_SCALE_FEJ=0|1 sets first_estimate_jacobians off|on, and
  // SLIDING_SCALE_TRACE=1 prints every 5 s the velocity and attitude errors and the gyro
  // bias against the simulator's.
  if (!std::getenv("SLIDING_SCALE_DEFAULTS")) options.max_features = 40;
  if (const char* keep = std::getenv("SLIDING_SCALE_KEEP"))
    options.keep_tracked_features = std::string(keep) != "0" ? "on" : "off";
  if (move_anchors) options.keep_tracked_features = "on";
  if (const char* seed_env = std::getenv("SLIDING_SCALE_SEED"))
    seed = std::strtoull(seed_env, nullptr, 10);
  if (const char* kf = std::getenv("SLIDING_SCALE_KF_INTERVAL"))
    options.keyframe_max_interval = std::atof(kf);
  if (const char* fej = std::getenv("SLIDING_SCALE_FEJ"))
    options.first_estimate_jacobians = std::string(fej) != "0" ? "on" : "off";
  const bool trace = std::getenv("SLIDING_SCALE_TRACE") != nullptr;
  SlidingWindowEstimator estimator(options, sensors);
  sim::SimulationStream stream(sim_options, sensors, seed);

  ScaleRun out;
  std::map<int, std::pair<double, int>> sums, sums_x;
  test::RunHooks hooks;
  Matrix15 P = Matrix15::Zero();
  P.diagonal() << 2400.0 * 2400.0 * Eigen::Vector3d::Ones(), 100.0 * Eigen::Vector3d::Ones(),
      1e-4 * Eigen::Vector3d::Ones(), 1e-6 * Eigen::Vector3d::Ones(),
      1e-4 * Eigen::Vector3d::Ones();
  hooks.prior_covariance = P;
  hooks.make_prior = [&](const NavState& truth) {
    NavState s = truth;
    if (noise_free) return s;
    s.p_WI.z() *= 1.2;  // flat ground at z = 0: 20% altitude error
    s.v_WI *= 1.2;
    out.initial_v_error = (s.v_WI - truth.v_WI).norm();
    return s;
  };
  hooks.on_frame = [&](const StateEstimate& est, const NavState& truth, const FrameTracks& f) {
    auto& [sum, n] = sums[static_cast<int>(f.t)];
    sum += (est.state.v_WI - truth.v_WI).norm();
    ++n;
    auto& [sum_x, n_x] = sums_x[static_cast<int>(f.t)];
    sum_x += std::abs(est.state.v_WI.x() - truth.v_WI.x());
    ++n_x;
    if (trace && std::fmod(f.t, 5.0) < 0.05) {
      const auto e = test::stateError(est.state, truth);  // [δp δv δθ δb_g δb_a]
      const Eigen::Vector3d dv = e.segment<3>(3), dth = e.segment<3>(6);
      const Eigen::Vector3d bg = 1e4 * est.state.b_g, bg_true = 1e4 * truth.b_g;
      std::printf("t %5.1f  dv %6.2f %6.2f %6.2f m/s  dtheta %6.3f %6.3f %6.3f mrad  "
                  "b_g %6.3f %6.3f %6.3f (true %6.3f %6.3f %6.3f) 1e-4 rad/s\n",
                  f.t, dv.x(), dv.y(), dv.z(), 1e3 * dth.x(), 1e3 * dth.y(), 1e3 * dth.z(),
                  bg.x(), bg.y(), bg.z(), bg_true.x(), bg_true.y(), bg_true.z());
    }
  };
  if (reveal_at > 0.0)
    hooks.filter = [&](FrameTracks* f) {
      if (f->t >= reveal_at) return;
      for (Observation& o : f->obs) {
        o.is_range_feature = false;
        o.range = 0.0;
      }
    };
  test::run(stream, estimator, hooks);
  if (estimator.status().diverged())
    std::printf("diverged at %.2f s: %s\n", estimator.status().t,
                estimator.status().reason.c_str());
  out.diverged = estimator.status().diverged();
  out.prior_scale_sigma = priorScaleSigma(SlidingWindowAccess::window(estimator));
  out.prior_yaw_sigma = priorYawSigma(SlidingWindowAccess::window(estimator));
  for (const auto& [s, v] : sums) out.v_error[s] = v.first / v.second;
  for (const auto& [s, v] : sums_x) out.vx_error[s] = v.first / v.second;
  std::printf("%s seed %llu, mean |dv| per second:", lrf_mode.c_str(),
              static_cast<unsigned long long>(seed));
  for (const auto& [s, e] : out.v_error)
    if (s % 5 == 0) std::printf(" %d:%.2f", s, e);
  std::printf("\n  |dv_x|:");
  for (const auto& [s, e] : out.vx_error)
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
  const ScaleRun run = runScaleTest("range_feature", 1, 60.0);
  ASSERT_FALSE(run.diverged);
  const int first = firstBelow(run, 0.1 * run.initial_v_error);
  EXPECT_GE(first, 0);
  EXPECT_LE(first, 60);
  // And it stays near: the mean over 40-60 s is below 15% of the initial error.
  const double late_error = meanError(run, 40, 60);
  std::printf("mean |dv| over 40-60 s: %.3f m/s (bound %.3f)\n", late_error,
              0.15 * run.initial_v_error);
  EXPECT_LT(late_error, 0.15 * run.initial_v_error);
  // The prior now holds the scale the range features measured.
  std::printf("prior scale sigma with range features: %.4f\n", run.prior_scale_sigma);
  EXPECT_LT(run.prior_scale_sigma, 0.05);
}

// DM-VIO's scenario: 30 s at the wrong scale marginalized into the prior, then range
// features. The reveal promotes their creation frames, so several states leave in one frame;
// each marginalization must carry the prior on (it once lost it, and with it the yaw gauge:
// a rank-deficient divergence at 30.1 s).
TEST(SlidingScaleTest, RangeFeaturesRevealedAfter30sCorrectTheScale) {
  const ScaleRun run = runScaleTest("range_feature", 1, 45.0, 30.0);
  ASSERT_FALSE(run.diverged);
  EXPECT_GT(meanError(run, 10, 30), 0.5 * run.initial_v_error);
  EXPECT_LT(meanError(run, 35, 45), 0.3 * run.initial_v_error);
  // The yaw, unobservable in VIO, is still held by the initial prior's 0.01 rad.
  std::printf("prior yaw sigma after the reveal: %.4f\n", run.prior_yaw_sigma);
  EXPECT_LT(run.prior_yaw_sigma, 0.02);
}

TEST(SlidingScaleTest, WithoutTheLrfTheScaleErrorStaysAndThePriorDoesNotLockIt) {
  const ScaleRun run = runScaleTest("none", 1, 40.0);
  ASSERT_FALSE(run.diverged);
  // Constant velocity: nothing observes scale. The wrong scale wanders (it crossed to
  // 3.3 m/s at 25 s on seed 1, back to 9.7 m/s at 30 s) but never settles at the truth: the
  // mean error over 10-40 s stays above 60% of the initial 10 m/s, and no second reaches
  // the 10% the range features reach.
  EXPECT_GT(meanError(run, 10, 40), 0.6 * run.initial_v_error);
  EXPECT_EQ(firstBelow(run, 0.1 * run.initial_v_error), -1);
  // After 40 s of visual-inertial data marginalized at the wrong scale, the prior still
  // leaves scale free: no more than the initial prior's 20% (σ_v 10 m/s at 50 m/s) said.
  std::printf("prior scale sigma without the LRF: %.4f\n", run.prior_scale_sigma);
  EXPECT_GT(run.prior_scale_sigma, 0.1);
}

// Moving a tracked feature's anchor (keep_tracked_features on) is an exact change of
// variable: on a noise-free flight started at the truth, where every factor is linearized at
// the truth and the scale and yaw gauges are exact null directions, the prior after 40 s
// holds no more on either than the initial prior did (σ_v 10 m/s at 50 m/s: σ_ε 0.2; yaw
// 0.01 rad). Measured 0.1992 and 0.0100; with the anchor-change Jacobian of the new anchor
// dropped, 0.0029 and 0.0010. With noise the same flight gives σ_ε 0.026 (0.16 retiring the
// features): the information moved anchors add comes from linearization points, not from
// the change of variable (docs/sliding_window.md, "Limits").
TEST(SlidingScaleTest, MovedAnchorsAddNoGaugeInformationOnANoiseFreeFlight) {
  const ScaleRun run =
      runScaleTest("none", 1, 40.0, 0.0, /*noise_free=*/true, /*move_anchors=*/true);
  ASSERT_FALSE(run.diverged);
  std::printf("noise-free, moved anchors: prior sigma_eps %.4f, yaw sigma %.4f\n",
              run.prior_scale_sigma, run.prior_yaw_sigma);
  EXPECT_GT(run.prior_scale_sigma, 0.19);
  EXPECT_GT(run.prior_yaw_sigma, 0.0099);
  // Started at the truth with exact data, the estimate stays there.
  for (const auto& [s, e] : run.v_error) EXPECT_LT(e, 1e-3) << "second " << s;
}

}  // namespace
}  // namespace sirvio

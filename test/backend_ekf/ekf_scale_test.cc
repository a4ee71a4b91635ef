#include <gtest/gtest.h>

#include <cmath>

#include "test/backend_ekf/ekf_sim_run.h"

// The paper's scale-observability test (config/scale_test.yaml): level flight 12000 m above
// flat ground at 50 m/s, the prior's position and velocity 20% too large.
namespace sirvio::test {
namespace {

EkfRun scaleRun(const std::string& mode, uint64_t seed, double duration) {
  SensorOptions sensors;
  sim::SimOptions sim = loadSim("config/scale_test.yaml", &sensors);
  sim.duration = duration;
  EkfOptions ekf;
  ekf.lrf_mode = mode;
  return runEkf(sim, sensors, ekf, seed, [](const NavState& t) { return scaledPrior(t, 0.2); });
}

// Largest |x-velocity error| over the run's samples in [t0, t1].
double worstVx(const EkfRun& run, double t0, double t1) {
  double worst = 0.0;
  for (const auto& s : run.samples)
    if (s.t >= t0 && s.t <= t1) worst = std::max(worst, std::abs(s.v_error.x()));
  return worst;
}

// Mean |x-velocity error| over the run's samples from t0 on (NaN without any).
double meanAbsVx(const EkfRun& run, double t0) {
  double sum = 0.0;
  int n = 0;
  for (const auto& s : run.samples)
    if (s.t >= t0) sum += std::abs(s.v_error.x()), ++n;
  return n > 0 ? sum / n : std::nan("");
}

TEST(EkfScaleTest, RangeFeaturesRecoverTheScaleWithin60s) {
  const EkfRun run = scaleRun("range_feature", 1, 60.0);
  ASSERT_FALSE(run.status.diverged()) << run.status.reason;
  const double v0 = std::abs(run.initial_v_error.x());
  ASSERT_NEAR(v0, 10.0, 1e-6);
  ASSERT_FALSE(run.samples.empty());
  const double end = worstVx(run, 55.0, 60.0);
  std::printf("range_feature: |vx error| %.2f m/s at start, worst %.3f m/s over 55-60 s, "
              "%.0f range features initialized\n",
              v0, end, run.sum("range_features_initialized"));
  EXPECT_GT(run.sum("range_features_initialized"), 0.0);
  EXPECT_LT(end, 0.1 * v0);
}

// Visual-only the scale is unobservable at constant velocity: the x-velocity error is not
// removed as with range features. It does wander (the EKF gains spurious information along
// the unobservable direction; docs/ekf.md, "Limits"): mean over 30-60 s 1.8, 7.7 and 1.1 m/s
// on seeds 1-3, so the check is on that mean against 10 % of the initial error, where range
// features end below 0.6 m/s.
TEST(EkfScaleTest, VisualOnlyKeepsTheScaleError) {
  const EkfRun run = scaleRun("none", 1, 60.0);
  ASSERT_FALSE(run.status.diverged()) << run.status.reason;
  const double v0 = std::abs(run.initial_v_error.x());
  const double mean = meanAbsVx(run, 30.0);
  ASSERT_TRUE(std::isfinite(mean));
  std::printf("visual-only: |vx error| %.2f m/s at start, mean %.3f m/s over 30-60 s\n", v0,
              mean);
  EXPECT_GT(mean, 0.1 * v0);
  EXPECT_EQ(run.sum("range_features_initialized"), 0.0);
}

// xVIO's range facet on the scale test with LRF-plane depth: it used to lose a feature to
// ρ < 0 at 2.6 s (whole-filter divergence before features were dropped); with the SLAM gate
// no longer rejecting 5 % of the inliers it keeps every feature (seeds 1-3), and the facet
// (exact on this flat ground) brings the velocity error down. The facet gate's rejections
// are counted.
TEST(EkfScaleTest, FacetModeKeepsItsFeaturesAndRecoversTheScale) {
  const EkfRun run = scaleRun("facet", 1, 60.0);
  ASSERT_FALSE(run.status.diverged()) << run.status.reason;
  const double v0 = std::abs(run.initial_v_error.x());
  const double mean = meanAbsVx(run, 30.0);
  ASSERT_TRUE(std::isfinite(mean));
  std::printf("facet: |vx error| %.2f m/s at start, mean %.3f m/s over 30-60 s, %.0f facet "
              "updates accepted, %.0f gated, %.0f features dropped\n",
              v0, mean, run.sum("facet_updates_accepted"), run.sum("facet_updates_gated"),
              run.sum("features_dropped"));
  EXPECT_EQ(run.sum("features_dropped"), 0.0);
  EXPECT_GT(run.sum("facet_updates_accepted"), 400.0);
  EXPECT_GT(run.sum("facet_updates_gated"), 0.0);
  EXPECT_LT(mean, 0.2 * v0);
}

}  // namespace
}  // namespace sirvio::test

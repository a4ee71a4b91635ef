#include "eval/run_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace sirvio {
namespace {

StateError error(double t, const Eigen::Vector3d& v, double nees) {
  StateError e;
  e.t = t;
  e.v = v;
  e.p = 2.0 * v;
  e.nees_p = e.nees_v = e.nees_theta = nees;
  return e;
}

EstimatorStatus running() {
  EstimatorStatus s;
  s.code = EstimatorStatus::Code::kRunning;
  return s;
}

TEST(RunMetrics, RmseFinalErrorNeesAndBandByHand) {
  RunMetrics m("ekf", "range_feature", EvalOptions{});
  m.addError(error(0.1, {1, 0, 2}, 1.0));
  m.addError(error(0.2, {-1, 0, 0}, 5.0));
  m.addError(error(0.3, {3, 4, 0}, 12.0));  // outside [0.216, 9.348]
  for (double ms : {1.0, 2.0, 3.0, 10.0}) m.addFrame(ms, 2.0 * ms, false);
  const RunSummary s = m.finish(running());
  EXPECT_EQ(s.frames, 3u);
  EXPECT_EQ(s.frames_given, 4u);
  EXPECT_NEAR(s.rmse_v.x(), std::sqrt(11.0 / 3.0), 1e-15);
  EXPECT_NEAR(s.rmse_v.y(), std::sqrt(16.0 / 3.0), 1e-15);
  EXPECT_NEAR(s.rmse_v.z(), std::sqrt(4.0 / 3.0), 1e-15);
  EXPECT_NEAR(s.rmse_p.x(), 2.0 * std::sqrt(11.0 / 3.0), 1e-14);
  EXPECT_EQ(s.final_error.t, 0.3);
  EXPECT_EQ(s.final_error.v.norm(), 5.0);
  EXPECT_NEAR(s.mean_nees_v, 6.0, 1e-15);
  EXPECT_NEAR(s.in_band_v, 2.0 / 3.0, 1e-15);
  // Final |ev| = 5 is not above the 5 m/s threshold.
  EXPECT_FALSE(s.diverged);
  EXPECT_EQ(s.frontend_ms_median, 2.5);
  EXPECT_NEAR(s.frontend_ms_p95, 8.95, 1e-12);  // 3 + 0.85 · (10 − 3)
  EXPECT_EQ(s.backend_ms_median, 5.0);
  EXPECT_NEAR(s.frames_per_second, 1000.0 * 4 / (16.0 * 3.0), 1e-9);
}

TEST(RunMetrics, DivergenceRule) {
  EvalOptions options;
  {
    RunMetrics m("ekf", "none", options);
    m.addError(error(1.0, {0, 0, 5.01}, 3.0));
    const RunSummary s = m.finish(running());
    EXPECT_TRUE(s.diverged);
    EXPECT_NE(s.divergence_reason.find("final velocity error 5.01"), std::string::npos);
  }
  {
    options.divergence_final_velocity_error = 6.0;  // the eval: threshold is honoured
    RunMetrics m("ekf", "none", options);
    m.addError(error(1.0, {0, 0, 5.01}, 3.0));
    EXPECT_FALSE(m.finish(running()).diverged);
  }
  {
    RunMetrics m("ekf", "none", options);
    m.addError(error(1.0, {0, std::numeric_limits<double>::quiet_NaN(), 0}, 3.0));
    m.addError(error(2.0, {0, 0, 0}, 3.0));
    const RunSummary s = m.finish(running());
    EXPECT_TRUE(s.diverged);
    EXPECT_NE(s.divergence_reason.find("non-finite"), std::string::npos);
    EXPECT_EQ(s.frames, 2u);
    EXPECT_EQ(s.in_band_v, 0.5);  // the NaN frame counts as outside
  }
  {
    RunMetrics m("sliding", "facet", options);
    m.addError(error(1.0, {0, 0, 0}, 3.0));
    EstimatorStatus status;
    status.code = EstimatorStatus::Code::kDiverged;
    status.reason = "covariance not positive definite";
    status.t = 0.7;
    const RunSummary s = m.finish(status);
    EXPECT_TRUE(s.diverged);
    EXPECT_NE(s.divergence_reason.find("back-end: covariance not positive definite"),
              std::string::npos);
  }
}

TEST(Quantile, InterpolatesOrderStatistics) {
  EXPECT_EQ(quantile({5.0}, 0.95), 5.0);
  EXPECT_EQ(quantile({4.0, 1.0, 3.0, 2.0}, 0.5), 2.5);
  EXPECT_EQ(quantile({4.0, 1.0, 3.0, 2.0}, 0.0), 1.0);
  EXPECT_EQ(quantile({4.0, 1.0, 3.0, 2.0}, 1.0), 4.0);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

}  // namespace
}  // namespace sirvio

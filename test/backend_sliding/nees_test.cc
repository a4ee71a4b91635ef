#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <random>

#include "backend_sliding/sliding_window_estimator.h"
#include "test/backend_sliding/sliding_test_support.h"

// Consistency of the newest-state covariance: velocity NEES over 20 feature-level runs with
// range features, each starting from a prior error drawn from the prior covariance.
namespace sirvio {
namespace {

// χ² quantiles for the 95% two-sided band: 3 dof (one run), 60 dof (mean of 20 runs × 3).
constexpr double kChi2_3_lo = 0.2158, kChi2_3_hi = 9.3484;
constexpr double kChi2_60_lo = 40.482, kChi2_60_hi = 83.298;

struct NeesSamples {
  std::map<int, std::vector<double>> by_frame;  // velocity NEES per frame index, per run
};

TEST(SlidingNees, VelocityNeesOver20RunsIsConsistent) {
  SensorOptions sensors;
  SlidingOptions options = test::testOptions();
  const int runs = 20;
  // NEES with the covariance as estimated, and scaled by 1/10 and 10 (a broken covariance).
  std::map<double, NeesSamples> samples;
  const std::vector<double> scales = {1.0, 0.1, 10.0};
  for (int run = 0; run < runs; ++run) {
    SlidingWindowEstimator estimator(options, sensors);
    sim::SimulationStream stream(test::lowFlight(6.0), sensors, 100 + run);
    std::mt19937_64 rng(1000 + run);
    test::RunHooks hooks = test::perturbedPriorHooks(rng);
    int frame = 0;
    hooks.on_frame = [&](const StateEstimate& est, const NavState& truth, const FrameTracks&) {
      const Eigen::Vector3d dv = est.state.v_WI - truth.v_WI;
      const Eigen::Matrix3d Pv = est.covariance.block<3, 3>(error_index::kVelocity,
                                                           error_index::kVelocity);
      for (double s : scales)
        samples[s].by_frame[frame].push_back(dv.dot((s * Pv).ldlt().solve(dv)));
      ++frame;
    };
    test::run(stream, estimator, hooks);
    ASSERT_FALSE(estimator.status().diverged()) << estimator.status().reason;
  }
  std::map<double, double> mean_in_band, single_in_band, mean_nees;
  for (double s : scales) {
    int frames = 0, in_mean = 0, in_single = 0, singles = 0;
    double sum = 0.0;
    for (const auto& [f, v] : samples[s].by_frame) {
      if (static_cast<int>(v.size()) != runs) continue;
      double mean = 0.0;
      for (double e : v) {
        mean += e / runs;
        in_single += (e >= kChi2_3_lo && e <= kChi2_3_hi) ? 1 : 0;
        ++singles;
      }
      in_mean += (mean >= kChi2_60_lo / runs && mean <= kChi2_60_hi / runs) ? 1 : 0;
      sum += mean;
      ++frames;
    }
    mean_in_band[s] = static_cast<double>(in_mean) / frames;
    single_in_band[s] = static_cast<double>(in_single) / singles;
    mean_nees[s] = sum / frames;
    std::printf("velocity NEES, covariance x%.1f: mean %.2f (3 expected), %.0f%% of frames with "
                "the 20-run mean in its 95%% band, %.0f%% of single samples in theirs\n",
                s, mean_nees[s], 100 * mean_in_band[s], 100 * single_in_band[s]);
  }
  // Floors a covariance ten times too small or too large misses.
  EXPECT_GT(single_in_band[1.0], 0.8);
  EXPECT_LT(single_in_band[0.1], 0.6);
  EXPECT_GT(mean_nees[1.0], 1.0);
  EXPECT_LT(mean_nees[1.0], 6.0);
  EXPECT_LT(mean_in_band[10.0], 0.1);
  EXPECT_LT(mean_in_band[0.1], 0.1);
}

}  // namespace
}  // namespace sirvio

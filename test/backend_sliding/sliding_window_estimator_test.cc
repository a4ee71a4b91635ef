#include "backend_sliding/sliding_window_estimator.h"

#include <gtest/gtest.h>

#include <random>

#include "test/backend_sliding/sliding_test_support.h"

namespace sirvio {
namespace {

using test::PriorSigmas;

TEST(SlidingWindowEstimator, NoiseFreeRunConvergesToTheTruth) {
  SensorOptions sensors;
  for (const std::string mode : {"range_feature", "none", "facet"}) {
    SlidingOptions options = test::testOptions();
    options.lrf_mode = mode;
    options.keep_tracked_features = "on";  // the change of anchor must keep the truth too
    SlidingWindowEstimator estimator(options, sensors);
    sim::SimulationStream stream(test::noiseFree(test::lowFlight(8.0)), sensors, 3);
    double worst_p = 0.0, worst_v = 0.0, worst_theta = 0.0;
    int frames = 0;
    double max_range = 0.0, moved = 0.0;
    test::RunHooks hooks;
    hooks.prior_covariance = PriorSigmas{}.covariance();
    hooks.make_prior = [](const NavState& truth) { return truth; };
    hooks.on_frame = [&](const StateEstimate& est, const NavState& truth, const FrameTracks&) {
      const auto e = test::stateError(est.state, truth);
      worst_p = std::max(worst_p, e.segment<3>(0).norm());
      worst_v = std::max(worst_v, e.segment<3>(3).norm());
      worst_theta = std::max(worst_theta, e.segment<3>(6).norm());
      ++frames;
      for (const auto& [name, value] : estimator.lastFrameDiagnostics())
        if (name == "range_features") max_range = std::max(max_range, value);
        else if (name == "moved_features") moved += value;
    };
    test::run(stream, estimator, hooks);
    SCOPED_TRACE(mode);
    ASSERT_FALSE(estimator.status().diverged()) << estimator.status().reason;
    EXPECT_GE(frames, 79);
    EXPECT_LT(worst_p, 1e-6);
    EXPECT_LT(worst_v, 1e-7);
    EXPECT_LT(worst_theta, 1e-9);
    // Features moved their anchor as their keyframes left, and the estimate stayed on the
    // truth through it.
    EXPECT_GT(moved, 0.0);
    const auto d = estimator.lastFrameDiagnostics();
    for (const auto& [name, value] : d) std::cout << name << "=" << value << " ";
    std::cout << "max range features " << max_range << "\n";
  }
}

}  // namespace
}  // namespace sirvio

#include "backend_sliding/feature_reanchor.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "backend_sliding/estimator_access.h"
#include "backend_sliding/marginalizer.h"
#include "backend_sliding/sliding_window_estimator.h"
#include "factors/anchored_inverse_depth.h"
#include "test/backend_sliding/sliding_test_support.h"

// A feature whose anchor keyframe is marginalized continues at its next keyframe: the same
// world point, a new (α, β, ρ), and factors on its remaining observations.
namespace sirvio {
namespace {

Eigen::Vector3d worldPoint(const WindowState& w, const WindowFeature& f,
                           const Eigen::Isometry3d& T_IC) {
  return featureWorldPoint(InverseDepthFeature(f.block),
                           isometryFromPoseBlock(w.frames.at(f.anchor).pose), T_IC);
}

struct Recorded {
  WindowState window;
  ImuLinks links;
  std::map<uint64_t, std::set<uint64_t>> range_feature_anchors;  // track → anchors seen
  double reanchored_diagnostic = 0.0;
};

Recorded runLowFlight(const SlidingOptions& options, const SensorOptions& sensors) {
  SlidingWindowEstimator estimator(options, sensors);
  sim::SimulationStream stream(test::lowFlight(8.0), sensors, 7);
  std::mt19937_64 rng(3);
  Recorded out;
  test::RunHooks hooks;
  hooks.prior_covariance = test::PriorSigmas{}.covariance();
  hooks.make_prior = [&](const NavState& truth) {
    return test::perturbed(truth, hooks.prior_covariance, rng);
  };
  hooks.on_frame = [&](const StateEstimate&, const NavState&, const FrameTracks&) {
    for (const auto& [track, f] : SlidingWindowAccess::window(estimator).features)
      if (f.is_range_feature) out.range_feature_anchors[track].insert(f.anchor);
    for (const auto& [name, value] : estimator.lastFrameDiagnostics())
      if (name == "reanchored_features") out.reanchored_diagnostic += value;
  };
  test::run(stream, estimator, hooks);
  EXPECT_FALSE(estimator.status().diverged()) << estimator.status().reason;
  out.window = SlidingWindowAccess::window(estimator);
  out.links = SlidingWindowAccess::imuLinks(estimator);
  return out;
}

TEST(FeatureReanchor, AFeatureWhoseAnchorLeavesKeepsItsWorldPointAndItsFactors) {
  const SensorOptions sensors;
  const Eigen::Isometry3d& T_IC = sensors.camera.T_IC;
  SlidingOptions options = test::testOptions();
  options.reanchor_features = true;
  Recorded run = runLowFlight(options, sensors);
  WindowState& w = run.window;
  const uint64_t oldest = w.frames.begin()->first;

  // The features anchored at the oldest state that the newest still sees.
  std::map<uint64_t, Eigen::Vector3d> before;
  for (const auto& [track, f] : w.features)
    if (f.anchor == oldest && w.newest().obs.count(track))
      before.emplace(track, worldPoint(w, f, T_IC));
  ASSERT_GE(before.size(), 3u);

  const WindowState untouched = w;
  ImuLinks links_copy = run.links;
  const WindowFactorBuilder builder(options, sensors);
  FactorCounts counts;
  const MarginalizationReport report =
      marginalizeOldest(w, run.links, builder.build(w, run.links, &counts), options, T_IC);
  EXPECT_EQ(report.reanchored, static_cast<int>(before.size()));
  EXPECT_FALSE(w.frames.count(oldest));

  const auto factors = builder.build(w, run.links, &counts);
  for (const auto& [track, p_before] : before) {
    SCOPED_TRACE(track);
    ASSERT_TRUE(w.features.count(track));
    const WindowFeature& f = w.features.at(track);
    EXPECT_TRUE(f.reanchored);
    EXPECT_FALSE(w.retired_tracks.count(track));
    // Its new anchor is the oldest remaining keyframe that sees it.
    for (const auto& [id, frame] : w.frames) {
      if (!frame.keyframe || !frame.obs.count(track)) continue;
      EXPECT_EQ(f.anchor, id);
      break;
    }
    EXPECT_NE(f.anchor, oldest);
    // The point does not move: (α, β, ρ) changed, p_W agrees to rounding (12 digits).
    EXPECT_LT((worldPoint(w, f, T_IC) - p_before).norm(), 1e-12 * p_before.norm() + 1e-9);
    const WindowFeature& old = untouched.features.at(track);
    EXPECT_GT((Eigen::Map<const Eigen::Vector3d>(f.block) -
               Eigen::Map<const Eigen::Vector3d>(old.block)).norm(),
              1e-6);
    // It still has factors: its anchor observation and ≥ 1 reprojection, no range factor.
    int anchor_factors = 0, reprojections = 0, range = 0;
    for (const WindowFactor& wf : factors) {
      if (std::find(wf.blocks.begin(), wf.blocks.end(), BlockRef::feature(track)) ==
          wf.blocks.end())
        continue;
      anchor_factors += wf.type == WindowFactor::Type::kAnchor;
      reprojections += wf.type == WindowFactor::Type::kReprojection;
      range += wf.type == WindowFactor::Type::kRangeFeature;
    }
    EXPECT_EQ(anchor_factors, 1);
    EXPECT_GE(reprojections, 1);
    EXPECT_EQ(range, 0);
  }

  // Without re-anchoring the same features retire.
  SlidingOptions off = options;
  off.reanchor_features = false;
  WindowState w_off = untouched;
  const MarginalizationReport r_off =
      marginalizeOldest(w_off, links_copy, builder.build(w_off, links_copy, &counts), off, T_IC);
  EXPECT_EQ(r_off.reanchored, 0);
  EXPECT_EQ(r_off.features, report.features);
  for (const auto& [track, p] : before) {
    EXPECT_FALSE(w_off.features.count(track));
    EXPECT_TRUE(w_off.retired_tracks.count(track));
  }
}

TEST(FeatureReanchor, RangeFeaturesOutliveTheirCreationKeyframe) {
  const SensorOptions sensors;
  SlidingOptions options = test::testOptions();
  options.reanchor_features = true;
  const Recorded run = runLowFlight(options, sensors);
  EXPECT_GT(run.reanchored_diagnostic, 0.0);
  int moved = 0;
  for (const auto& [track, anchors] : run.range_feature_anchors) moved += anchors.size() >= 2;
  std::printf("re-anchored features over the run %.0f, range features with >= 2 anchors %d "
              "of %zu\n",
              run.reanchored_diagnostic, moved, run.range_feature_anchors.size());
  EXPECT_GE(moved, 1);
}

}  // namespace
}  // namespace sirvio

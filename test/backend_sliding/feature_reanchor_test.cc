#include "backend_sliding/feature_reanchor.h"

#include <ceres/covariance.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "backend_sliding/estimator_access.h"
#include "backend_sliding/marginalizer.h"
#include "backend_sliding/sliding_window_estimator.h"
#include "factors/anchored_inverse_depth.h"
#include "test/backend_sliding/sliding_test_support.h"

// A feature whose anchor keyframe is marginalized keeps its block, anchored at its next
// keyframe: the same world point, a new (α, β, ρ), a prior on it holding what the leaving
// state knew of it (its observation there, its range), and factors on its remaining
// observations.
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
  double moved_diagnostic = 0.0;
};

Recorded runLowFlight(const SlidingOptions& options, const SensorOptions& sensors) {
  SlidingWindowEstimator estimator(options, sensors);
  sim::SimulationStream stream(test::lowFlight(8.0), sensors, 7);
  std::mt19937_64 rng(3);
  Recorded out;
  test::RunHooks hooks = test::perturbedPriorHooks(rng);
  hooks.on_frame = [&](const StateEstimate&, const NavState&, const FrameTracks&) {
    for (const auto& [track, f] : SlidingWindowAccess::window(estimator).features)
      if (f.is_range_feature) out.range_feature_anchors[track].insert(f.anchor);
    for (const auto& [name, value] : estimator.lastFrameDiagnostics())
      if (name == "moved_features") out.moved_diagnostic += value;
  };
  test::run(stream, estimator, hooks);
  EXPECT_FALSE(estimator.status().diverged()) << estimator.status().reason;
  out.window = SlidingWindowAccess::window(estimator);
  out.links = SlidingWindowAccess::imuLinks(estimator);
  return out;
}

// σ_ρ / ρ of every window feature, from the window's whole information (prior included).
std::map<uint64_t, double> relativeRhoSigmas(WindowState& w, const ImuLinks& links,
                                             const WindowFactorBuilder& builder) {
  FactorCounts counts;
  const auto factors = builder.build(w, links, &counts);
  auto problem = builder.problem(w, factors);
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (const auto& [track, f] : w.features) blocks.emplace_back(f.block, f.block);
  std::map<uint64_t, double> out;
  if (!covariance.Compute(blocks, problem.get())) return out;
  for (const auto& [track, f] : w.features) {
    double c[9];
    covariance.GetCovarianceBlock(f.block, f.block, c);
    out[track] = std::sqrt(c[8]) / f.block[2];
  }
  return out;
}

TEST(FeatureReanchor, AFeatureWhoseAnchorLeavesKeepsItsWorldPointAndItsFactors) {
  const SensorOptions sensors;
  const Eigen::Isometry3d& T_IC = sensors.camera.T_IC;
  SlidingOptions options = test::testOptions();
  options.keep_tracked_features = "on";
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
  EXPECT_EQ(report.moved, static_cast<int>(before.size()));
  EXPECT_FALSE(w.frames.count(oldest));

  const auto factors = builder.build(w, run.links, &counts);
  for (const auto& [track, p_before] : before) {
    SCOPED_TRACE(track);
    ASSERT_TRUE(w.features.count(track));
    const WindowFeature& f = w.features.at(track);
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
    // It is in the new prior, with a linearization point in its new anchor.
    EXPECT_NE(std::find(w.prior->blocks.begin(), w.prior->blocks.end(),
                        BlockRef::feature(track)),
              w.prior->blocks.end());
    EXPECT_TRUE(f.block_lin.has_value());
    EXPECT_TRUE(f.first_anchor_factors_in_prior);
    // It still has factors: its anchor observation and ≥ 1 reprojection, no range factor
    // (the range, measured from the leaving camera, is in the prior).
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

  // Without keep_tracked_features the same features are eliminated and retire.
  SlidingOptions off = options;
  off.keep_tracked_features = "off";
  WindowState w_off = untouched;
  const MarginalizationReport r_off =
      marginalizeOldest(w_off, links_copy, builder.build(w_off, links_copy, &counts), off, T_IC);
  EXPECT_EQ(r_off.moved, 0);
  EXPECT_EQ(r_off.features, report.features + report.moved);
  for (const auto& [track, p] : before) {
    EXPECT_FALSE(w_off.features.count(track));
    EXPECT_TRUE(w_off.retired_tracks.count(track));
  }
}

// A range feature whose creation keyframe has left still holds its depth to the LRF's
// precision: the range information went into the prior on its block, not away with it.
TEST(FeatureReanchor, RangeFeaturesKeepTheirDepthAfterTheirCreationKeyframe) {
  const SensorOptions sensors;
  SlidingOptions options = test::testOptions();
  options.keep_tracked_features = "on";
  Recorded run = runLowFlight(options, sensors);
  EXPECT_GT(run.moved_diagnostic, 0.0);
  const WindowFactorBuilder builder(options, sensors);
  const auto rel_sigma = relativeRhoSigmas(run.window, run.links, builder);
  ASSERT_FALSE(rel_sigma.empty());
  std::vector<double> ordinary;
  double worst_range = 0.0;
  int moved_range_features = 0;
  for (const auto& [track, f] : run.window.features) {
    if (!f.is_range_feature) {
      ordinary.push_back(rel_sigma.at(track));
      continue;
    }
    if (!f.first_anchor_factors_in_prior) continue;
    ++moved_range_features;
    // Against what its range alone says of its depth, σ_r / r.
    worst_range = std::max(worst_range, rel_sigma.at(track) / (sensors.lrf.sigma / f.range));
  }
  ASSERT_FALSE(ordinary.empty());
  std::nth_element(ordinary.begin(), ordinary.begin() + ordinary.size() / 2, ordinary.end());
  const double median_ordinary = ordinary[ordinary.size() / 2];
  std::printf("moved features over the run %.0f; range features moved %d, worst sigma_rho/rho "
              "%.2f x sigma_r/r; ordinary features median sigma_rho/rho %.2e\n",
              run.moved_diagnostic, moved_range_features, worst_range, median_ordinary);
  ASSERT_GE(moved_range_features, 1);
  int anchors = 0;
  for (const auto& [track, a] : run.range_feature_anchors)
    anchors = std::max(anchors, static_cast<int>(a.size()));
  EXPECT_GE(anchors, 2);
  // Measured 1.01 (seed 7): the depth is the LRF's. Had the range left with the keyframe,
  // parallax alone would give about the ordinary features' 8.8e-3, 3.5 times σ_r / r.
  EXPECT_LT(worst_range, 1.5);
  EXPECT_GT(median_ordinary, 2.0 * sensors.lrf.sigma / 400.0);
}

}  // namespace
}  // namespace sirvio

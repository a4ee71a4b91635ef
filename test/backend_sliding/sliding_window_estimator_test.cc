#include "backend_sliding/sliding_window_estimator.h"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "backend_sliding/estimator_access.h"
#include "backend_sliding/window_factors.h"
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

struct FeatureBookkeeping {
  int readmitted = 0;             // (track, anchor) pairs of tracks that had retired
  int observation_reused = 0;     // a readmitted feature anchored at or before its retirement
  int ordinary_with_prior = 0, ordinary_without_prior = 0, range_with_prior = 0;
  int facets_in_prior = 0, facets_rebuilt_from_prior = 0;
};

// Features retire with their anchor (keep_tracked_features off) on a 12 s low flight; the
// window's bookkeeping is read after every image.
FeatureBookkeeping runRetiring(const std::string& lrf_mode, bool readmit) {
  const SensorOptions sensors;
  SlidingOptions options = test::testOptions();
  options.lrf_mode = lrf_mode;
  options.keep_tracked_features = "off";
  options.readmit_tracks = readmit;
  SlidingWindowEstimator estimator(options, sensors);
  const WindowFactorBuilder builder(options, sensors);
  sim::SimulationStream stream(test::lowFlight(12.0), sensors, 5);
  std::mt19937_64 rng(9);
  FeatureBookkeeping out;
  std::set<std::pair<uint64_t, uint64_t>> seen;
  test::RunHooks hooks = test::perturbedPriorHooks(rng);
  hooks.on_frame = [&](const StateEstimate&, const NavState&, const FrameTracks&) {
    WindowState w = SlidingWindowAccess::window(estimator);
    for (const auto& [track, f] : w.features) {
      if (f.is_range_feature) {
        out.range_with_prior += f.depth_prior ? 1 : 0;
      } else {
        ++(f.depth_prior ? out.ordinary_with_prior : out.ordinary_without_prior);
      }
      const auto retired = w.retired_tracks.find(track);
      if (retired == w.retired_tracks.end() || !seen.insert({track, f.anchor}).second) continue;
      ++out.readmitted;
      if (f.anchor <= retired->second) ++out.observation_reused;
    }
    FactorCounts counts;
    for (const WindowFactor& f : builder.build(w, SlidingWindowAccess::imuLinks(estimator), &counts))
      if (f.type == WindowFactor::Type::kRangeFacet &&
          w.frames.at(f.blocks.front().id).facet_in_prior)
        ++out.facets_rebuilt_from_prior;
    for (const auto& [id, frame] : w.frames) out.facets_in_prior += frame.facet_in_prior ? 1 : 0;
  };
  test::run(stream, estimator, hooks);
  EXPECT_FALSE(estimator.status().diverged()) << estimator.status().reason;
  return out;
}

// A track whose feature was marginalized with its anchor comes back as a new feature, from
// images after those whose observations the prior holds; with readmit_tracks off it never
// does. New ordinary features carry the LRF-plane depth prior with the LRF, none without.
TEST(SlidingWindowEstimator, RetiredTracksReturnFromLaterImagesOnly) {
  const FeatureBookkeeping on = runRetiring("range_feature", true);
  std::printf("readmitted %d, ordinary features with / without a depth prior %d / %d\n",
              on.readmitted, on.ordinary_with_prior, on.ordinary_without_prior);
  EXPECT_GE(on.readmitted, 10);
  EXPECT_EQ(on.observation_reused, 0);
  EXPECT_GT(on.ordinary_with_prior, 0);
  EXPECT_EQ(on.ordinary_without_prior, 0);  // every image has an LRF reading here
  EXPECT_EQ(on.range_with_prior, 0);        // the range factor measures their depth

  const FeatureBookkeeping off = runRetiring("range_feature", false);
  EXPECT_EQ(off.readmitted, 0);

  const FeatureBookkeeping visual = runRetiring("none", true);
  EXPECT_GE(visual.readmitted, 10);
  EXPECT_EQ(visual.ordinary_with_prior, 0);  // the pose-prior plane is a starting value only
}

// A range facet whose vertex feature left with the oldest state goes into the prior with it;
// its image's reading is then used, and no new facet is built from it.
TEST(SlidingWindowEstimator, AFacetInThePriorIsNotBuiltAgain) {
  const FeatureBookkeeping facet = runRetiring("facet", true);
  std::printf("window frames whose facet is in the prior, summed over images: %d\n",
              facet.facets_in_prior);
  EXPECT_GT(facet.facets_in_prior, 0);
  EXPECT_EQ(facet.facets_rebuilt_from_prior, 0);
}

// Faults injected into the window between two images of a visual-only low flight, each
// of which made the next solve fail before the features went with them:
//  - a feature whose depth puts it behind the cameras (seen in 65 of the 83 visual-only
//    divergences of the 100-run Monte Carlo: "Residual and Jacobian evaluation failed");
//  - a feature seen by its anchor alone, without a depth prior (the other 18: "information
//    matrix singular").
// Each feature goes, the run goes on, and the first is counted in features_dropped.
struct InjectedFault {
  bool behind_camera = false;
  bool without_information = false;
};

struct FaultRun {
  bool diverged = false;
  std::string reason;
  double dropped = 0.0;
  bool corrupted_gone = false, unobserved_gone = false;
};

FaultRun runWithFault(const InjectedFault& fault) {
  const SensorOptions sensors;
  SlidingOptions options = test::testOptions();
  options.lrf_mode = "none";
  SlidingWindowEstimator estimator(options, sensors);
  sim::SimulationStream stream(test::lowFlight(6.0), sensors, 11);
  std::mt19937_64 rng(4);
  test::RunHooks hooks = test::perturbedPriorHooks(rng);
  FaultRun out;
  int frame = 0;
  uint64_t corrupted = 0;
  constexpr uint64_t kUnobserved = 1u << 30;  // no track of the simulator has this id
  hooks.on_frame = [&](const StateEstimate&, const NavState&, const FrameTracks&) {
    ++frame;
    WindowState& w = SlidingWindowAccess::mutableWindow(estimator);
    for (const auto& [name, value] : estimator.lastFrameDiagnostics())
      if (name == "features_dropped") out.dropped = value;
    if (frame == 31) {
      out.corrupted_gone = corrupted != 0 && !w.features.count(corrupted);
      out.unobserved_gone = !w.features.count(kUnobserved);
    }
    if (frame != 30) return;
    ASSERT_FALSE(w.features.empty());
    if (fault.behind_camera) {
      WindowFeature& f = w.features.begin()->second;
      corrupted = f.track;
      f.block[2] = -f.block[2];  // the point behind its anchor's camera
    }
    if (fault.without_information) {
      WindowFeature f;
      f.track = kUnobserved;
      f.anchor = w.newest().frame;
      f.block[2] = 1e-3;
      f.anchor_uv = Eigen::Vector2d(0.1, -0.1);
      w.features.emplace(f.track, f);
    }
  };
  test::run(stream, estimator, hooks);
  out.diverged = estimator.status().diverged();
  out.reason = estimator.status().reason;
  return out;
}

TEST(SlidingWindowEstimator, AFeatureBehindItsCamerasIsDroppedNotADivergence) {
  const FaultRun clean = runWithFault({});
  ASSERT_FALSE(clean.diverged) << clean.reason;
  EXPECT_EQ(clean.dropped, 0.0);
  const FaultRun run = runWithFault({true, false});
  ASSERT_FALSE(run.diverged) << run.reason;
  EXPECT_EQ(run.dropped, 1.0);
  EXPECT_TRUE(run.corrupted_gone);
}

TEST(SlidingWindowEstimator, AFeatureWithoutDepthInformationLeavesTheWindow) {
  const FaultRun run = runWithFault({false, true});
  ASSERT_FALSE(run.diverged) << run.reason;
  EXPECT_TRUE(run.unobserved_gone);
}

}  // namespace
}  // namespace sirvio

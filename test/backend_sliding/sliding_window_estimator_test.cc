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

}  // namespace
}  // namespace sirvio

#include "backend_sliding/sliding_window_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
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

// A feature the prior holds cannot leave, but the newest state's observation of it can: at
// image 55 of a range-feature flight such a feature is put behind every camera (ρ < 0) with
// its observations kept by no window state but its anchor, so that the next image's own
// observation does not evaluate. It is dropped, counted, and the run goes on; without the
// fallback the smoother diverged ("the solve cannot start").
TEST(SlidingWindowEstimator, ANewestObservationOfAPriorFeatureBehindItsCameraIsDropped) {
  const SensorOptions sensors;
  SlidingOptions options = test::testOptions();
  options.lrf_mode = "range_feature";
  SlidingWindowEstimator estimator(options, sensors);
  sim::SimulationStream stream(test::lowFlight(7.0), sensors, 12);
  std::mt19937_64 rng(5);
  test::RunHooks hooks = test::perturbedPriorHooks(rng);
  int frame = 0;
  uint64_t corrupted = 0;
  double dropped_observations = 0.0, dropped_features = 0.0;
  hooks.on_frame = [&](const StateEstimate&, const NavState&, const FrameTracks&) {
    ++frame;
    for (const auto& [name, value] : estimator.lastFrameDiagnostics())
      if (name == "observations_dropped") dropped_observations = value;
      else if (name == "features_dropped") dropped_features = value;
    if (frame != 55) return;
    WindowState& w = SlidingWindowAccess::mutableWindow(estimator);
    ASSERT_TRUE(w.prior.has_value());
    for (auto& [track, f] : w.features) {
      const auto& blocks = w.prior->blocks;
      if (f.is_range_feature || !w.newest().obs.count(track) ||
          std::find(blocks.begin(), blocks.end(), BlockRef::feature(track)) == blocks.end())
        continue;
      corrupted = track;
      f.block[2] = -std::abs(f.block[2]);
      for (auto& [id, wf] : w.frames)
        if (id != f.anchor) wf.obs.erase(track);
      break;
    }
  };
  test::run(stream, estimator, hooks);
  ASSERT_NE(corrupted, 0u) << "no feature of the prior was seen by the newest state";
  ASSERT_FALSE(estimator.status().diverged()) << estimator.status().reason;
  EXPECT_GE(frame, 69);
  EXPECT_GE(dropped_observations, 1.0);
  EXPECT_EQ(dropped_features, 0.0);
}

// solve_images keyframes_after_first_window: every image is solved until the first state
// leaves the window, then only keyframes (and promotions); keyframes solves only those from
// the start. The three modes on the same 8 s range-feature flight (seed 13).
TEST(SlidingWindowEstimator, KeyframesAfterTheFirstWindowSolveEveryImageUntilAStateLeaves) {
  const SensorOptions sensors;
  struct Count {
    int solved_before = 0, images_before = 0, solved_after = 0, images_after = 0;
    double final_velocity_error = 0.0;
  };
  auto run = [&](const std::string& solve_images) {
    SlidingOptions options = test::testOptions();
    options.lrf_mode = "range_feature";
    options.solve_images = solve_images;
    SlidingWindowEstimator estimator(options, sensors);
    sim::SimulationStream stream(test::lowFlight(8.0), sensors, 13);
    std::mt19937_64 rng(13);
    test::RunHooks hooks = test::perturbedPriorHooks(rng);
    Count c;
    hooks.on_frame = [&](const StateEstimate& est, const NavState& truth, const FrameTracks&) {
      const WindowState& w = SlidingWindowAccess::window(estimator);
      const bool solved = estimator.lastFrameDiagnostics().front().second > 0.0;
      // The first state (image 1, or 0 before the first image) is still the oldest.
      const bool before = w.frames.begin()->first <= 1;
      (before ? c.images_before : c.images_after) += 1;
      (before ? c.solved_before : c.solved_after) += solved ? 1 : 0;
      c.final_velocity_error = test::stateError(est.state, truth).segment<3>(3).norm();
    };
    test::run(stream, estimator, hooks);
    EXPECT_FALSE(estimator.status().diverged()) << estimator.status().reason;
    std::printf("%s: %d of %d images solved before a state left, %d of %d after; final |dv| "
                "%.3f m/s\n",
                solve_images.c_str(), c.solved_before, c.images_before, c.solved_after,
                c.images_after, c.final_velocity_error);
    return c;
  };
  const Count every = run("every"), keyframes = run("keyframes"),
              hybrid = run("keyframes_after_first_window");
  ASSERT_GT(every.images_before, 20);
  ASSERT_GT(every.images_after, 20);
  EXPECT_EQ(every.solved_before + every.solved_after, every.images_before + every.images_after);
  EXPECT_LT(keyframes.solved_before, keyframes.images_before / 2);
  EXPECT_EQ(hybrid.solved_before, hybrid.images_before);
  EXPECT_LT(hybrid.solved_after, hybrid.images_after / 2);
  // The last image is reported from the last keyframe's solution carried by the IMU: on a
  // short flight it ends where solving every image ends (0.592, 0.597, 0.598 m/s).
  EXPECT_NEAR(keyframes.final_velocity_error, every.final_velocity_error, 0.05);
  EXPECT_NEAR(hybrid.final_velocity_error, every.final_velocity_error, 0.05);
}

TEST(SlidingWindowEstimator, AFeatureWithoutDepthInformationLeavesTheWindow) {
  const FaultRun run = runWithFault({false, true});
  ASSERT_FALSE(run.diverged) << run.reason;
  EXPECT_TRUE(run.unobserved_gone);
}

struct FacetGateRun {
  int readings = 0;      // LRF readings given
  int corrupted = 0;     // of them, made twice too long
  // Corrupted readings the gate tested (a facet could be built for them), and accepted.
  std::set<double> corrupted_tested, corrupted_accepted;
  double gated = 0.0;    // facets_gated summed over the frames
  double v_error = 0.0;  // mean |δv| over the last 5 s
  bool diverged = false;
};

// Low flight over flat ground in facet mode; every fifth LRF reading from 5 s on is twice too
// long when `corrupt` (a beam through a gap to a canyon floor).
FacetGateRun runFacetGate(double gate_probability, bool corrupt) {
  SensorOptions sensors;
  SlidingOptions options = test::testOptions();
  options.lrf_mode = "facet";
  options.facet_chi2_probability = gate_probability;
  SlidingWindowEstimator estimator(options, sensors);
  sim::SimulationStream stream(test::lowFlight(25.0), sensors, 5);
  std::mt19937_64 rng(8);
  test::RunHooks hooks = test::perturbedPriorHooks(rng);
  FacetGateRun out;
  int frame = 0, late = 0;
  std::set<double> corrupted_t;
  hooks.filter = [&](FrameTracks* f) {
    if (f->range) ++out.readings;
    if (corrupt && f->range && f->t >= 5.0 && ++frame % 5 == 0) {
      f->range->range *= 2.0;
      ++out.corrupted;
      corrupted_t.insert(f->t);
    }
  };
  hooks.on_frame = [&](const StateEstimate& est, const NavState& truth, const FrameTracks& f) {
    for (const auto& [name, value] : estimator.lastFrameDiagnostics())
      if (name == "facets_gated" && std::isfinite(value)) out.gated += value;
    using Gate = WindowFrame::FacetGate;
    for (const auto& [id, w] : SlidingWindowAccess::window(estimator).frames)
      if (corrupted_t.count(w.t) && w.facet_gate != Gate::kUntested) {
        out.corrupted_tested.insert(w.t);
        if (w.facet_gate == Gate::kAccepted) out.corrupted_accepted.insert(w.t);
      }
    if (f.t >= 20.0) {
      out.v_error += (est.state.v_WI - truth.v_WI).norm();
      ++late;
    }
  };
  test::run(stream, estimator, hooks);
  out.diverged = estimator.status().diverged();
  out.v_error /= std::max(late, 1);
  return out;
}

// xVIO's χ² gate on the facet: the outlier readings are refused where they are first tested,
// and the estimate stays where the clean readings put it. Without the gate they enter the
// solves, where on this flight the window's Huber loss bounds their pull (measured: no worse).
TEST(SlidingWindowEstimator, TheFacetGateRefusesRangeOutliers) {
  const FacetGateRun clean = runFacetGate(0.95, false);
  const FacetGateRun gated = runFacetGate(0.95, true);
  const FacetGateRun open = runFacetGate(1.0, true);
  std::printf("clean: %d readings, %.0f gated, |dv| %.3f; outliers: %d of them, %zu tested, "
              "%zu accepted, %.0f gated in all, |dv| %.3f; no gate: %.0f gated, |dv| %.3f\n",
              clean.readings, clean.gated, clean.v_error, gated.corrupted,
              gated.corrupted_tested.size(), gated.corrupted_accepted.size(), gated.gated,
              gated.v_error, open.gated, open.v_error);
  ASSERT_FALSE(clean.diverged || gated.diverged || open.diverged);
  ASSERT_GE(gated.corrupted, 40);
  // Every outlier that reached a facet is refused (the others had no triangle around the
  // beam), besides what the clean flight refuses...
  EXPECT_GE(gated.corrupted_tested.size(), 15u);
  EXPECT_TRUE(gated.corrupted_accepted.empty());
  // ...which is about the gate's 5 % of the inliers: a gate whose Σ left out the window's
  // covariance (the features' depths carry most of the variance) refuses 15.5 % of them.
  EXPECT_LT(clean.gated, 0.1 * clean.readings);
  EXPECT_LT(gated.v_error, clean.v_error + 0.1);
  EXPECT_EQ(open.gated, 0.0);
}

}  // namespace
}  // namespace sirvio

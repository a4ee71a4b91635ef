#include "backend_ekf/ekf_estimator.h"

#include <gtest/gtest.h>

#include <limits>

#include "core/error.h"
#include "test/backend_ekf/ekf_sim_run.h"

// The Estimator contract (core/estimator.h) on EkfEstimator: refused inputs, divergence,
// diagnostics, the estimate's time.
namespace sirvio::test {
namespace {

struct Recorded {
  std::vector<sim::SimEvent> events;
  NavState first_truth;
};

// 3 s of the scale test's feature-level stream.
const Recorded& recorded() {
  static const Recorded r = [] {
    SensorOptions sensors;
    sim::SimOptions sim = loadSim("config/scale_test.yaml", &sensors);
    sim.duration = 3.0;
    sim::SimulationStream stream(sim, sensors, 4);
    Recorded out;
    sim::SimEvent e;
    while (stream.next(&e)) {
      if (out.events.empty()) {
        out.first_truth = e.truth;
        out.first_truth.t = e.imu.t;
      }
      out.events.push_back(e);
    }
    return out;
  }();
  return r;
}

InitialState prior() {
  Matrix15 P = Matrix15::Identity() * 1e-4;
  P.topLeftCorner<3, 3>() *= 1e4;
  return InitialState(recorded().first_truth, P);
}

SensorOptions sensors() {
  SensorOptions s;
  loadSim("config/scale_test.yaml", &s);
  return s;
}

TEST(EkfEstimatorTest, RefusesInputBeforeInitialize) {
  EkfEstimator ekf(EkfOptions{}, sensors());
  EXPECT_EQ(ekf.status().code, EstimatorStatus::Code::kUninitialized);
  FrameTracks f;
  f.t = 0.1;
  f.obs.resize(1);
  EXPECT_FALSE(ekf.addFrame(f).accepted);
  EXPECT_FALSE(ekf.addImu(ImuSample{}).accepted);
  EXPECT_EQ(ekf.lastFrameDiagnostics().size(), EkfEstimator(EkfOptions{}, sensors())
                                                    .lastFrameDiagnostics()
                                                    .size());
}

TEST(EkfEstimatorTest, InvalidPriorThrows) {
  EkfEstimator ekf(EkfOptions{}, sensors());
  Matrix15 P = Matrix15::Identity();
  P(0, 0) = -1.0;
  EXPECT_THROW(ekf.initialize(InitialState(recorded().first_truth, P)), Error);
}

TEST(EkfEstimatorTest, RunsAndRefusesBadSamplesWithoutChangingTheEstimate) {
  EkfEstimator ekf(EkfOptions{}, sensors());
  ekf.initialize(prior());
  std::vector<std::string> names;
  int frames = 0;
  for (const sim::SimEvent& e : recorded().events) {
    if (e.kind == sim::SimEvent::Kind::kImu) {
      ASSERT_TRUE(ekf.addImu(e.imu).accepted);
      continue;
    }
    if (e.kind != sim::SimEvent::Kind::kTracks) continue;
    ASSERT_TRUE(ekf.addFrame(e.tracks).accepted);
    ++frames;
    EXPECT_NEAR(ekf.estimate().state.t, e.tracks.t, 1e-9);
    const FrameDiagnostics d = ekf.lastFrameDiagnostics();
    std::vector<std::string> n;
    for (const auto& [k, v] : d) n.push_back(k);
    if (names.empty()) names = n;
    EXPECT_EQ(n, names);

    const StateEstimate before = ekf.estimate();
    // The same frame again, an empty frame, an older IMU sample and a NaN sample: refused.
    EXPECT_FALSE(ekf.addFrame(e.tracks).accepted);
    FrameTracks empty;
    empty.t = e.tracks.t + 0.001;
    EXPECT_FALSE(ekf.addFrame(empty).accepted);
    std::vector<std::string> n2;
    for (const auto& [k, v] : ekf.lastFrameDiagnostics()) n2.push_back(k);
    EXPECT_EQ(n2, names);
    ImuSample old;
    old.t = e.tracks.t - 0.05;
    EXPECT_FALSE(ekf.addImu(old).accepted);
    ImuSample nan;
    nan.t = e.tracks.t + 0.001;
    nan.accel.x() = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(ekf.addImu(nan).accepted);
    EXPECT_EQ(ekf.estimate().state.p_WI, before.state.p_WI);
    EXPECT_EQ(ekf.estimate().covariance, before.covariance);
    EXPECT_EQ(ekf.status().code, EstimatorStatus::Code::kRunning);
  }
  EXPECT_EQ(frames, 31);
  const StateEstimate est = ekf.estimate();
  EXPECT_TRUE(est.covariance.allFinite());
  const NavState truth = recorded().events.back().truth;
  EXPECT_LT((est.state.v_WI - truth.v_WI).norm(), 1.0);
}

TEST(EkfEstimatorTest, AnImuGapBeyondTheLimitIsReportedAsDivergence) {
  EkfOptions options;
  options.max_imu_gap = 0.05;
  EkfEstimator ekf(options, sensors());
  ekf.initialize(prior());
  int imu = 0;
  for (const sim::SimEvent& e : recorded().events) {
    if (e.kind != sim::SimEvent::Kind::kImu) continue;
    ++imu;
    if (imu > 100 && imu < 120) continue;  // 0.1 s without IMU
    const InputStatus s = ekf.addImu(e.imu);
    if (imu < 100) {
      ASSERT_TRUE(s.accepted);
    }
    if (imu == 120) {
      EXPECT_FALSE(s.accepted);
      EXPECT_TRUE(ekf.status().diverged());
      EXPECT_NE(ekf.status().reason.find("gap"), std::string::npos);
      EXPECT_NEAR(ekf.status().t, e.imu.t, 1e-12);
    }
  }
  EXPECT_TRUE(ekf.status().diverged());
  FrameTracks f;
  f.t = 10.0;
  f.obs.resize(1);
  EXPECT_FALSE(ekf.addFrame(f).accepted);  // stays diverged
}

// A gap within the limit is bridged by holding the last sample: the estimate still follows.
TEST(EkfEstimatorTest, ShortImuGapsAreBridged) {
  EkfEstimator ekf(EkfOptions{}, sensors());
  ekf.initialize(prior());
  int imu = 0;
  for (const sim::SimEvent& e : recorded().events) {
    if (e.kind == sim::SimEvent::Kind::kImu) {
      ++imu;
      if (imu % 10 == 0) continue;  // every tenth sample lost
      ASSERT_TRUE(ekf.addImu(e.imu).accepted);
    } else if (e.kind == sim::SimEvent::Kind::kTracks) {
      ASSERT_TRUE(ekf.addFrame(e.tracks).accepted);
    }
  }
  EXPECT_FALSE(ekf.status().diverged());
  EXPECT_LT((ekf.estimate().state.v_WI - recorded().events.back().truth.v_WI).norm(), 1.0);
}

}  // namespace
}  // namespace sirvio::test

namespace sirvio::test {
namespace {

double sumOf(const FrameDiagnostics& d, const std::string& name) {
  for (const auto& [k, v] : d)
    if (k == name) return v;
  ADD_FAILURE() << "no diagnostic " << name;
  return 0.0;
}

// A feature whose inverse depth leaves [min_rho, max_rho] is a per-feature failure: it leaves
// the state (counted in features_dropped) and the filter keeps running; the track is never
// initialized again. With min_rho above every feature's ρ, each feature goes at its first
// update.
TEST(EkfEstimatorTest, FeaturesOutsideTheDepthBoundsAreDroppedNotDiverged) {
  for (const bool tight : {false, true}) {
    EkfOptions options;
    if (tight) options.min_rho = 1.0;  // nothing in the scene is within 1 m
    EkfEstimator ekf(options, sensors());
    ekf.initialize(prior());
    double dropped = 0, initialized = 0, last_features = 0;
    for (const sim::SimEvent& e : recorded().events) {
      if (e.kind == sim::SimEvent::Kind::kImu) ekf.addImu(e.imu);
      if (e.kind != sim::SimEvent::Kind::kTracks) continue;
      ASSERT_TRUE(ekf.addFrame(e.tracks).accepted);
      const FrameDiagnostics d = ekf.lastFrameDiagnostics();
      dropped += sumOf(d, "features_dropped");
      initialized += sumOf(d, "features_initialized") + sumOf(d, "range_features_initialized");
      last_features = sumOf(d, "slam_features");
    }
    EXPECT_EQ(ekf.status().code, EstimatorStatus::Code::kRunning) << ekf.status().reason;
    if (!tight) {
      EXPECT_EQ(dropped, 0.0);
      continue;
    }
    EXPECT_GT(dropped, 5.0);
    // Nearly every initialized feature leaves by the drop (a few by a lost track first).
    EXPECT_GE(dropped, 0.95 * (initialized - last_features));
    EXPECT_LE(dropped, initialized - last_features);
  }
}

TEST(EkfEstimatorTest, BoundsOnTheInverseDepthMustBeOrdered) {
  EkfOptions options;
  options.min_rho = 2.0;
  options.max_rho = 1.0;
  EXPECT_THROW(EkfEstimator(options, sensors()), Error);
}

// The range feature's anchor is its creation image's clone, found by time: a refused image
// between creation and maturity does not shift it, and when the creation image itself was
// refused the feature is missed instead of anchored at a wrong clone.
TEST(EkfEstimatorTest, RangeFeatureAnchorSurvivesARefusedImage) {
  // The first range feature of the stream and the index of its creation frame.
  const std::vector<sim::SimEvent>& events = recorded().events;
  std::vector<size_t> frames;
  for (size_t i = 0; i < events.size(); ++i)
    if (events[i].kind == sim::SimEvent::Kind::kTracks) frames.push_back(i);
  size_t creation = 0;
  uint64_t id = 0;
  for (size_t k = 1; k < frames.size() && !id; ++k)
    for (const Observation& o : events[frames[k]].tracks.obs)
      if (o.is_range_feature && o.track_length == 1) id = o.track_id, creation = k;
  ASSERT_NE(id, 0u) << "no range feature in the first 3 s";
  ASSERT_LT(creation + 9, frames.size());

  for (const size_t refused : {creation + 4, creation}) {
    EkfEstimator ekf(EkfOptions{}, sensors());
    ekf.initialize(prior());
    double initialized = 0, missed = 0;
    for (size_t i = 0; i < events.size(); ++i) {
      const sim::SimEvent& e = events[i];
      if (e.kind == sim::SimEvent::Kind::kImu) ekf.addImu(e.imu);
      if (e.kind != sim::SimEvent::Kind::kTracks) continue;
      FrameTracks frame = e.tracks;
      const bool refuse = i == frames[refused];
      if (refuse) frame.obs.front().uv.x() = std::numeric_limits<double>::quiet_NaN();
      ASSERT_EQ(ekf.addFrame(frame).accepted, !refuse);
      if (refuse) continue;
      const FrameDiagnostics d = ekf.lastFrameDiagnostics();
      if (i == frames[creation + 9]) {
        initialized = sumOf(d, "range_features_initialized");
        missed = sumOf(d, "range_features_missed");
      }
    }
    ASSERT_FALSE(ekf.status().diverged()) << ekf.status().reason;
    if (refused == creation) {
      EXPECT_EQ(initialized, 0.0);
      EXPECT_EQ(missed, 1.0);
    } else {
      EXPECT_EQ(initialized, 1.0);
      EXPECT_EQ(missed, 0.0);
    }
  }
}

}  // namespace
}  // namespace sirvio::test

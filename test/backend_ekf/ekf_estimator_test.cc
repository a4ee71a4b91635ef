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
    if (imu < 100) ASSERT_TRUE(s.accepted);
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

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "backend_sliding/sliding_window_estimator.h"
#include "core/config.h"
#include "core/error.h"
#include "test/backend_sliding/sliding_test_support.h"

// Bad input: refused with a reason (never thrown, never silently used), the estimate left
// as it was; bad options and priors are Errors.
namespace sirvio {
namespace {

NavState hover() {
  NavState s;
  s.p_WI = Eigen::Vector3d(0, 0, 400);
  return s;
}

ImuSample still(double t) {
  ImuSample s;
  s.t = t;
  s.accel = Eigen::Vector3d(0, 0, 3.721);
  return s;
}

FrameTracks someTracks(double t) {
  FrameTracks f;
  f.t = t;
  for (uint64_t k = 0; k < 20; ++k) {
    Observation o;
    o.track_id = k;
    o.uv = Eigen::Vector2d(0.05 * (k % 5) - 0.1, 0.05 * (k / 5) - 0.1);
    o.track_length = 1;
    f.obs.push_back(o);
  }
  return f;
}

TEST(SlidingBadInput, FrameAndImuBeforeInitializeAreRefused) {
  SlidingWindowEstimator e(SlidingOptions{}, SensorOptions{});
  EXPECT_EQ(e.status().code, EstimatorStatus::Code::kUninitialized);
  EXPECT_FALSE(e.addImu(still(0.0)).accepted);
  const InputStatus s = e.addFrame(someTracks(0.1));
  EXPECT_FALSE(s.accepted);
  EXPECT_NE(s.reason.find("initialize"), std::string::npos);
}

TEST(SlidingBadInput, OutOfOrderNonFiniteAndEmptyInputsAreRefused) {
  SlidingWindowEstimator e(SlidingOptions{}, SensorOptions{});
  e.initialize(InitialState(hover(), test::PriorSigmas{}.covariance()));
  for (int k = 0; k <= 20; ++k) ASSERT_TRUE(e.addImu(still(0.005 * k)).accepted);
  EXPECT_FALSE(e.addImu(still(0.05)).accepted);  // back in time
  EXPECT_FALSE(e.addImu(still(0.1)).accepted);   // repeated time
  ImuSample nan = still(0.2);
  nan.gyro.x() = NAN;
  EXPECT_FALSE(e.addImu(nan).accepted);

  ASSERT_TRUE(e.addFrame(someTracks(0.1)).accepted);
  const StateEstimate before = e.estimate();
  EXPECT_FALSE(e.addFrame(someTracks(0.05)).accepted);  // out of order
  EXPECT_FALSE(e.addFrame(FrameTracks{0.15, {}, std::nullopt}).accepted);  // empty
  FrameTracks bad = someTracks(0.15);
  bad.obs[3].uv.y() = INFINITY;
  EXPECT_FALSE(e.addFrame(bad).accepted);
  FrameTracks bad_range = someTracks(0.15);
  bad_range.range = RangeSample{0.15, -3.0};
  EXPECT_FALSE(e.addFrame(bad_range).accepted);
  EXPECT_EQ(e.estimate().state.t, before.state.t);
  EXPECT_EQ(e.estimate().state.p_WI, before.state.p_WI);
  EXPECT_FALSE(e.status().diverged());
  EXPECT_EQ(e.lastFrameDiagnostics().front().first, "solved");
  EXPECT_EQ(e.lastFrameDiagnostics().front().second, 0.0);
}

TEST(SlidingBadInput, ImuGapsAreBridgedAndCounted) {
  SlidingWindowEstimator e(SlidingOptions{}, SensorOptions{});
  e.initialize(InitialState(hover(), test::PriorSigmas{}.covariance()));
  for (int k = 0; k <= 10; ++k) ASSERT_TRUE(e.addImu(still(0.005 * k)).accepted);
  ASSERT_TRUE(e.addImu(still(0.5)).accepted);  // a 0.45 s gap
  ASSERT_TRUE(e.addFrame(someTracks(0.5)).accepted);
  double gaps = -1.0;
  for (const auto& [name, value] : e.lastFrameDiagnostics())
    if (name == "imu_gaps") gaps = value;
  EXPECT_EQ(gaps, 1.0);
  // Hovering, held readings: the state stays where it was.
  EXPECT_LT((e.estimate().state.p_WI - hover().p_WI).norm(), 1e-6);
  EXPECT_TRUE(e.estimate().covariance.allFinite());
}

TEST(SlidingBadInput, InvalidPriorAndTwiceInitializeThrow) {
  SlidingWindowEstimator e(SlidingOptions{}, SensorOptions{});
  Matrix15 P = test::PriorSigmas{}.covariance();
  P(0, 0) = -1.0;
  EXPECT_THROW(e.initialize(InitialState(hover(), P)), Error);
  e.initialize(InitialState(hover(), test::PriorSigmas{}.covariance()));
  EXPECT_THROW(e.initialize(InitialState(hover(), test::PriorSigmas{}.covariance())), Error);
}

TEST(SlidingOptions, ConfigSectionReadsPrintsAndRejectsUnknownKeys) {
  SlidingOptions o;
  ConfigFile::fromString("sliding:\n  window_size: 15\n  lrf_mode: facet\n  robust_loss: cauchy\n")
      .read("sliding", o);
  EXPECT_EQ(o.window_size, 15);
  EXPECT_EQ(o.lrf_mode, "facet");
  EXPECT_EQ(o.depthInit(), "lrf_plane");
  o.lrf_mode = "none";
  EXPECT_EQ(o.depthInit(), "pose_prior");
  SlidingOptions back;
  ConfigFile::fromString(printConfig("sliding", o)).read("sliding", back);
  EXPECT_EQ(back.window_size, 15);
  EXPECT_EQ(back.robust_loss, "cauchy");
  SlidingOptions p;
  EXPECT_THROW(ConfigFile::fromString("sliding:\n  windowsize: 3\n").read("sliding", p), Error);
  EXPECT_THROW(ConfigFile::fromString("sliding:\n  lrf_mode: laser\n").read("sliding", p), Error);
  EXPECT_THROW(ConfigFile::fromString("sliding:\n  window_size: 1\n").read("sliding", p), Error);
  // The facet gate's probability lies in (0, 1]; 1 turns the gate off.
  for (const char* bad : {"0", "-0.5", "1.5", "nan"}) {
    try {
      ConfigFile::fromString(std::string("sliding:\n  facet_chi2_probability: ") + bad + "\n")
          .read("sliding", p);
      ADD_FAILURE() << "facet_chi2_probability " << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("facet_chi2_probability"), std::string::npos)
          << e.what();
    }
  }
  ConfigFile::fromString("sliding:\n  facet_chi2_probability: 1\n").read("sliding", p);
  EXPECT_EQ(p.facet_chi2_probability, 1.0);
  SlidingOptions out_of_range;
  out_of_range.facet_chi2_probability = 0.0;
  EXPECT_THROW(SlidingWindowEstimator(out_of_range, SensorOptions{}), Error);
}

// auto: range features keep their tracked features and are then marginalized at the current
// estimate; the other modes retire them with first estimates; on and off override auto.
TEST(SlidingOptions, AutoKeepsTrackedFeaturesWithRangeFeaturesOnly) {
  SlidingOptions o;
  for (const char* mode : {"none", "facet", "range_feature"}) {
    o.lrf_mode = mode;
    const bool range_features = std::string(mode) == "range_feature";
    EXPECT_EQ(o.keepsTrackedFeatures(), range_features) << mode;
    EXPECT_EQ(o.firstEstimateJacobians(), !range_features) << mode;
  }
  o.lrf_mode = "range_feature";
  o.first_estimate_jacobians = "on";
  EXPECT_TRUE(o.firstEstimateJacobians());
  o.lrf_mode = "facet";
  o.keep_tracked_features = "on";
  o.first_estimate_jacobians = "auto";
  EXPECT_TRUE(o.keepsTrackedFeatures());
  EXPECT_FALSE(o.firstEstimateJacobians());
  o.first_estimate_jacobians = "off";
  o.keep_tracked_features = "off";
  EXPECT_FALSE(o.firstEstimateJacobians());
  // The old boolean spelling is refused with the key's name.
  SlidingOptions p;
  try {
    ConfigFile::fromString("sliding:\n  first_estimate_jacobians: true\n").read("sliding", p);
    ADD_FAILURE() << "first_estimate_jacobians: true was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("first_estimate_jacobians"), std::string::npos)
        << e.what();
  }
  ConfigFile::fromString("sliding:\n  first_estimate_jacobians: off\n").read("sliding", p);
  EXPECT_FALSE(p.firstEstimateJacobians());
}

}  // namespace
}  // namespace sirvio

// Hostile streams (issue 13, docs/reliability.md): a clean feature-level simulated descent
// with one hostile edit each, fed to every back-end and LRF mode through core's Estimator
// interface (built by eval's makeEstimator). Each edit has one documented behaviour: the
// input is refused with a reason and the run goes on close to the truth, or the back-end
// stops cleanly (kDiverged with a reason). The estimate is finite throughout either way.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/time.h"
#include "eval/estimator_factory.h"
#include "eval/eval_options.h"
#include "eval/initial_state.h"
#include "sim/simulation.h"

namespace sirvio {
namespace {

// A descent from 1500 m over flat ground: tracks mature after 1 s, range features are made
// once a second. Flat, because ctest runs every case in its own process and the canyon
// takes seconds to build. The smoother's solves are bounded by iterations, not by time.
const char* kConfig = R"(
sim:
  terrain:
    type: flat
  trajectory:
    type: mahd_descent
    start_altitude: 1500
sliding:
  max_solver_time: 1000  # a wall-clock budget is not reproducible
)";

// The stream's seed; SIRVIO_HOSTILE_SEED runs the same checks on another descent.
uint64_t streamSeed() {
  const char* s = std::getenv("SIRVIO_HOSTILE_SEED");
  return s ? std::strtoull(s, nullptr, 10) : 11;
}

constexpr double kEditTime = 3.0;  // s after the start: every edit lands here

// One input handed to an estimator, in stream order.
struct Input {
  bool is_imu = true;
  ImuSample imu;
  FrameTracks frame;
};
using Stream = std::vector<Input>;

struct Scene {
  ConfigFile config = ConfigFile::fromString(kConfig, "hostile_stream_test");
  SensorOptions sensors;
  Stream inputs;
  NavState first_truth;                 // at the first IMU sample, biases included
  std::map<int64_t, NavState> truth;    // at every frame time (ns) of the clean stream
};

// The clean stream of `duration` s, simulated once per test binary and duration.
const Scene& scene(double duration) {
  static std::map<double, std::unique_ptr<Scene>> scenes;
  std::unique_ptr<Scene>& s = scenes[duration];
  if (s) return *s;
  s = std::make_unique<Scene>();
  sim::SimOptions sim;
  s->config.read("sensors", s->sensors);
  s->config.read("sim", sim);
  sim.mode = "features";
  sim.duration = duration;
  sim::SimulationStream stream(sim, s->sensors, streamSeed());
  sim::SimEvent e;
  while (stream.next(&e)) {
    if (e.kind == sim::SimEvent::Kind::kImu) {
      if (s->inputs.empty()) {
        s->first_truth = e.truth;
        s->first_truth.t = e.imu.t;
      }
      s->inputs.push_back({true, e.imu, {}});
    } else if (e.kind == sim::SimEvent::Kind::kTracks) {
      s->inputs.push_back({false, {}, e.tracks});
      s->truth[toNanoseconds(e.tracks.t)] = stream.groundTruth(e.tracks.t);
    }
  }
  return *s;
}

// Index of the first IMU sample (or frame, with a range when asked) at or after t.
size_t firstImuAt(const Stream& s, double t) {
  for (size_t i = 0; i < s.size(); ++i)
    if (s[i].is_imu && s[i].imu.t >= t) return i;
  ADD_FAILURE() << "no IMU sample after t = " << t;
  return 0;
}
size_t firstFrameAt(const Stream& s, double t, bool with_range = false) {
  for (size_t i = 0; i < s.size(); ++i)
    if (!s[i].is_imu && s[i].frame.t >= t && (!with_range || s[i].frame.range)) return i;
  ADD_FAILURE() << "no frame after t = " << t;
  return 0;
}

struct FrameResult {
  double t = 0.0;                  // the estimate's time
  double p_error = NAN, v_error = NAN;  // |p − p_true|, |v − v_true| when the truth is known
  bool finite = true;
  FrameDiagnostics diagnostics;
};

struct StreamRun {
  std::vector<InputStatus> inputs;  // one per input, in order
  std::vector<FrameResult> frames;  // one per frame given
  EstimatorStatus status;

  double maxError(double t_from, bool velocity) const {
    double m = 0.0;
    for (const FrameResult& f : frames)
      if (f.t >= t_from && std::isfinite(f.p_error)) m = std::max(m, velocity ? f.v_error : f.p_error);
    return m;
  }
  size_t framesCompared(double t_from) const {
    size_t n = 0;
    for (const FrameResult& f : frames) n += f.t >= t_from && std::isfinite(f.p_error);
    return n;
  }
  bool allFinite() const {
    for (const FrameResult& f : frames)
      if (!f.finite) return false;
    return true;
  }
  double sum(const std::string& name) const {
    double s = 0.0;
    for (const FrameResult& f : frames)
      for (const auto& [n, v] : f.diagnostics)
        if (n == name && std::isfinite(v)) s += v;
    return s;
  }
};

std::pair<std::string, std::string> split(const std::string& name) {
  const size_t cut = name.find('_');
  return {name.substr(0, cut), name.substr(cut + 1)};
}

// Feeds the inputs to a new estimator from the truth prior at the first IMU sample.
StreamRun runStream(const std::string& name, const Scene& scene, const Stream& inputs) {
  const auto [backend, mode] = split(name);
  std::unique_ptr<Estimator> est = makeEstimator(backend, mode, scene.config, scene.sensors);
  est->initialize(truthPrior(scene.first_truth, InitOptions{}));
  StreamRun r;
  for (const Input& in : inputs) {
    r.inputs.push_back(in.is_imu ? est->addImu(in.imu) : est->addFrame(in.frame));
    if (in.is_imu) continue;
    const StateEstimate x = est->estimate();
    FrameResult f;
    f.t = x.state.t;
    f.finite = x.state.p_WI.allFinite() && x.state.v_WI.allFinite() &&
               x.state.q_WI.coeffs().allFinite() && x.covariance.allFinite();
    if (auto it = scene.truth.find(toNanoseconds(x.state.t)); it != scene.truth.end()) {
      f.p_error = (x.state.p_WI - it->second.p_WI).norm();
      f.v_error = (x.state.v_WI - it->second.v_WI).norm();
    }
    f.diagnostics = est->lastFrameDiagnostics();
    r.frames.push_back(f);
  }
  r.status = est->status();
  return r;
}

// The clean run of each estimator, once.
const StreamRun& cleanRun(const std::string& name, double duration) {
  static std::map<std::pair<std::string, double>, StreamRun> runs;
  auto it = runs.find({name, duration});
  if (it == runs.end())
    it = runs.emplace(std::make_pair(name, duration), runStream(name, scene(duration), scene(duration).inputs))
             .first;
  return it->second;
}

class HostileStream : public ::testing::TestWithParam<std::string> {
 protected:
  const std::string& name() const { return GetParam(); }
  bool isEkf() const { return name().rfind("ekf", 0) == 0; }
  bool rangeFeatures() const { return split(name()).second == "range_feature"; }

  StreamRun runEdited(const Stream& edited, double duration = 8.0) {
    return runStream(name(), scene(duration), edited);
  }

  static void expectRefused(const StreamRun& r, size_t index, const std::string& reason) {
    ASSERT_LT(index, r.inputs.size());
    EXPECT_FALSE(r.inputs[index].accepted) << "input " << index;
    EXPECT_NE(r.inputs[index].reason.find(reason), std::string::npos)
        << "reason '" << r.inputs[index].reason << "' lacks '" << reason << "'";
  }

  // Skip-and-go-on: the back-end still runs at the end, every estimate is finite, and after
  // the edit its errors stay within those of the clean run (a margin for the lost input).
  void expectKeepsRunning(const StreamRun& r, double duration = 8.0, double t_from = kEditTime) {
    const StreamRun& clean = cleanRun(name(), duration);
    EXPECT_FALSE(r.status.diverged()) << r.status.reason;
    EXPECT_TRUE(r.allFinite());
    ASSERT_FALSE(clean.status.diverged()) << clean.status.reason;
    EXPECT_GE(r.framesCompared(t_from), clean.framesCompared(t_from) - 5);
    const double p_clean = clean.maxError(t_from, false), v_clean = clean.maxError(t_from, true);
    EXPECT_LE(r.maxError(t_from, false), 1.5 * p_clean + 1.0) << "clean " << p_clean << " m";
    EXPECT_LE(r.maxError(t_from, true), 1.5 * v_clean + 0.3) << "clean " << v_clean << " m/s";
  }

  // The LRF reading at the first frame with one after the edit time becomes `range`: the
  // frame is refused in every mode (an impossible reading says the frame's data are bad).
  void expectLrfReadingSkipped(double range, const std::string& reason) {
    Stream s = scene(8.0).inputs;
    const size_t j = firstFrameAt(s, kEditTime, true);
    s[j].frame.range->range = range;
    const StreamRun r = runEdited(s);
    expectRefused(r, j, reason);
    expectKeepsRunning(r);
  }

  // A clean stop: diverged with the reason, refusing what follows, the estimate finite and
  // no later than the stop.
  static void expectStopped(const StreamRun& r, const std::string& reason, double t_stop) {
    EXPECT_TRUE(r.status.diverged());
    EXPECT_NE(r.status.reason.find(reason), std::string::npos) << r.status.reason;
    EXPECT_TRUE(r.allFinite());
    ASSERT_FALSE(r.frames.empty());
    EXPECT_LE(r.frames.back().t, t_stop + 1e-9);
    EXPECT_FALSE(r.inputs.back().accepted);
  }
};

TEST_P(HostileStream, NanImuSampleIsSkipped) {
  Stream s = scene(8.0).inputs;
  const size_t k = firstImuAt(s, kEditTime);
  s[k].imu.accel.x() = NAN;
  const StreamRun r = runEdited(s);
  expectRefused(r, k, "non-finite");
  EXPECT_TRUE(r.inputs[k + 1].accepted);
  expectKeepsRunning(r);
}

TEST_P(HostileStream, InfImuSampleIsSkipped) {
  Stream s = scene(8.0).inputs;
  const size_t k = firstImuAt(s, kEditTime);
  s[k].imu.gyro.z() = INFINITY;
  const StreamRun r = runEdited(s);
  expectRefused(r, k, "non-finite");
  expectKeepsRunning(r);
}

// The IMU samples in (kEditTime, kEditTime + gap) removed.
Stream withImuGap(const Stream& clean, double gap) {
  Stream s;
  for (const Input& in : clean)
    if (!(in.is_imu && in.imu.t > kEditTime && in.imu.t < kEditTime + gap)) s.push_back(in);
  return s;
}

// Beyond the longest gap a back-end bridges by holding the last reading (ekf.max_imu_gap
// 0.1 s, sliding.max_imu_gap 1 s), it refuses the frames in the gap and stops at the first
// sample after it: 10 s of a descent are no interval to integrate one reading over.
TEST_P(HostileStream, TenSecondImuGapStops) {
  const double duration = 16.0;
  const Stream s = withImuGap(scene(duration).inputs, 10.0);
  const size_t after = firstImuAt(s, kEditTime + 10.0);
  const StreamRun r = runEdited(s, duration);
  expectRefused(r, firstFrameAt(s, kEditTime + 1.5), "after the last IMU sample");
  expectRefused(r, after, "IMU gap");
  expectStopped(r, "IMU gap", kEditTime + (isEkf() ? 0.1 : 1.0) + 1e-6);
}

// Half a second: beyond the EKF's limit, within the smoother's, which holds the last reading
// (the contract allows it), warns and counts the gap; on this constant-velocity descent the
// held reading is still right, so it stays close to the truth.
TEST_P(HostileStream, HalfSecondImuGap) {
  const Stream s = withImuGap(scene(8.0).inputs, 0.5);
  const size_t after = firstImuAt(s, kEditTime + 0.5);
  const StreamRun r = runEdited(s);
  if (isEkf()) {
    expectRefused(r, after, "IMU gap");
    expectStopped(r, "IMU gap", kEditTime + 0.1 + 1e-6);
  } else {
    EXPECT_TRUE(r.inputs[after].accepted) << r.inputs[after].reason;
    EXPECT_GE(r.sum("imu_gaps"), 1.0);
    expectKeepsRunning(r);
  }
}

TEST_P(HostileStream, DuplicatedImuStampIsSkipped) {
  Stream s = scene(8.0).inputs;
  const size_t k = firstImuAt(s, kEditTime);
  Input copy = s[k];
  copy.imu.accel *= 2.0;  // another reading at the same stamp: neither may be used twice
  s.insert(s.begin() + k + 1, copy);
  const StreamRun r = runEdited(s);
  EXPECT_TRUE(r.inputs[k].accepted);
  expectRefused(r, k + 1, "out of order");
  expectKeepsRunning(r);
}

TEST_P(HostileStream, OutOfOrderImuStampIsSkipped) {
  Stream s = scene(8.0).inputs;
  size_t k = firstImuAt(s, kEditTime);
  while (!(s[k].is_imu && s[k + 1].is_imu)) ++k;  // two IMU samples in a row
  std::swap(s[k], s[k + 1]);
  const StreamRun r = runEdited(s);
  EXPECT_TRUE(r.inputs[k].accepted);
  expectRefused(r, k + 1, "out of order");
  expectKeepsRunning(r);
}

TEST_P(HostileStream, DuplicatedFrameIsSkipped) {
  Stream s = scene(8.0).inputs;
  const size_t j = firstFrameAt(s, kEditTime);
  s.insert(s.begin() + j + 1, s[j]);
  const StreamRun r = runEdited(s);
  EXPECT_TRUE(r.inputs[j].accepted);
  expectRefused(r, j + 1, "out of order");
  expectKeepsRunning(r);
}

// Frame j comes after frame j + 1 (and the IMU between them).
TEST_P(HostileStream, OutOfOrderFrameIsSkipped) {
  Stream s = scene(8.0).inputs;
  const size_t j = firstFrameAt(s, kEditTime);
  const size_t next = firstFrameAt(s, s[j].frame.t + 1e-6);
  const Input late = s[j];
  s.insert(s.begin() + next + 1, late);
  s.erase(s.begin() + j);
  const StreamRun r = runEdited(s);
  EXPECT_TRUE(r.inputs[next - 1].accepted);
  expectRefused(r, next, "out of order");
  expectKeepsRunning(r);
}

TEST_P(HostileStream, FrameWithoutTracksIsSkipped) {
  Stream s = scene(8.0).inputs;
  const size_t j = firstFrameAt(s, kEditTime);
  s[j].frame.obs.clear();
  const StreamRun r = runEdited(s);
  expectRefused(r, j, "without");
  expectKeepsRunning(r);
}

// A thousand new tracks at random pixels (fresh ids, seen once, as a front-end would hand a
// burst of texture) on top of the frame's own: accepted, none used before it matures.
TEST_P(HostileStream, FrameWithAThousandFreshTracksIsUsed) {
  Stream s = scene(8.0).inputs;
  const size_t j = firstFrameAt(s, kEditTime);
  const PinholeCamera camera = scene(8.0).sensors.camera.camera();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, scene(8.0).sensors.camera.width),
      v(0.0, scene(8.0).sensors.camera.height);
  for (uint64_t k = 0; k < 1000; ++k) {
    Observation o;
    o.track_id = (uint64_t{1} << 40) + k;
    o.uv = camera.pixelToNormalized(Eigen::Vector2d(u(rng), v(rng)));
    s[j].frame.obs.push_back(o);
  }
  const StreamRun r = runEdited(s);
  EXPECT_TRUE(r.inputs[j].accepted) << r.inputs[j].reason;
  expectKeepsRunning(r);
}

TEST_P(HostileStream, ZeroRangeIsSkipped) { expectLrfReadingSkipped(0.0, "not positive"); }

TEST_P(HostileStream, NegativeRangeIsSkipped) { expectLrfReadingSkipped(-350.0, "not positive"); }

TEST_P(HostileStream, NanRangeIsSkipped) { expectLrfReadingSkipped(NAN, "not finite"); }

TEST_P(HostileStream, RangeBeyondMaxRangeIsSkipped) {
  expectLrfReadingSkipped(2.0 * scene(8.0).sensors.lrf.max_range, "beyond max_range");
}

// A range feature first seen 200 images ago, long out of the window (and of the EKF's
// clones): it has no anchor state, so it is not used, and the frame is.
TEST_P(HostileStream, RangeFeatureOlderThanTheWindowIsNotUsed) {
  Stream s = scene(8.0).inputs;
  const size_t j = firstFrameAt(s, kEditTime, true);
  size_t edited = 0;
  for (size_t i = j; i < s.size() && edited < 5; ++i) {
    if (s[i].is_imu) continue;
    Observation o;
    o.track_id = uint64_t{1} << 41;
    o.is_range_feature = true;
    o.range = s[j].frame.range->range;
    o.track_length = 200 + static_cast<int>(edited++);
    s[i].frame.obs.push_back(o);
  }
  const StreamRun r = runEdited(s);
  EXPECT_TRUE(r.inputs[j].accepted) << r.inputs[j].reason;
  if (rangeFeatures()) {
    EXPECT_GE(r.sum(isEkf() ? "range_features_missed" : "range_features_lost"), 1.0);
  }
  expectKeepsRunning(r);
}

// Every stamp from one IMU sample on is 5 s earlier: the first sample after the jump stops
// the back-end (its integration time would no longer be the vehicle's); nothing after it is
// used and the estimate stays the one before the jump.
TEST_P(HostileStream, ClockJumpingBackStops) {
  Stream s = scene(8.0).inputs;
  const size_t k = firstImuAt(s, kEditTime);
  const double t_jump = s[k - 1].is_imu ? s[k - 1].imu.t : s[k - 1].frame.t;
  for (size_t i = k; i < s.size(); ++i) {
    if (s[i].is_imu) {
      s[i].imu.t -= 5.0;
    } else {
      s[i].frame.t -= 5.0;
      if (s[i].frame.range) s[i].frame.range->t -= 5.0;
    }
  }
  const StreamRun r = runEdited(s);
  expectRefused(r, k, "clock went back");
  expectStopped(r, "clock went back", t_jump);
  for (size_t i = k; i < s.size(); ++i) EXPECT_FALSE(r.inputs[i].accepted) << i;
}

INSTANTIATE_TEST_SUITE_P(AllEstimators, HostileStream,
                         ::testing::Values("ekf_none", "ekf_facet", "ekf_range_feature",
                                           "sliding_none", "sliding_facet",
                                           "sliding_range_feature"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace sirvio

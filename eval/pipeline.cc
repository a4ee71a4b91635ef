#include "eval/pipeline.h"

#include <glog/logging.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include "core/cpu_clock.h"
#include "core/error.h"
#include "backend_ekf/ekf_estimator.h"
#include "eval/facet_truth.h"
#include "eval/initial_state.h"
#include "eval/result_files.h"
#include "eval/state_error.h"
#include "frontend/feature_tracker.h"
#include "frontend/frame_stream.h"
#include "frontend/score_series.h"

namespace sirvio {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Lane {
  EstimatorRun* run;
  std::unique_ptr<EstimatorOutput> output;
  RunMetrics metrics;
  double pending_ms = 0.0;  // IMU propagation since the last frame
  double cpu_s = 0.0;       // IMU and frame calls, CPU of this thread
  std::optional<double> last_t;  // the last estimate time compared, so a refused frame's
                                 // unchanged estimate is counted once (as in errors.csv)
};

// The next event; when the source fails on a fatal input (an image that cannot be read, ...)
// the run stops, but what it wrote is kept: every lane's files are closed so their rows reach
// the disk, OUT/error.txt says where and why, and the Error says so too.
bool nextOrStop(FrameStream& stream, StreamEvent* e, std::vector<Lane>& lanes, size_t frames,
                const std::string& out_dir) {
  try {
    return stream.next(e);
  } catch (const Error& error) {
    const std::string why = "stopped after " + std::to_string(frames) + " frames: " + error.what();
    for (Lane& lane : lanes) lane.output->close();
    const fs::path note = fs::path(out_dir) / "error.txt";
    std::ofstream(note) << why << "\n";
    throw Error(why + " (the results up to there are kept in " + out_dir + ", see " +
                note.string() + ")");
  }
}

}  // namespace

PipelineResult runPipeline(MeasurementSource& source, const SensorOptions& sensors,
                           const GroundTruth& truth, std::vector<EstimatorRun>& estimators,
                           const PipelineOptions& options) {
  const auto start = Clock::now();
  if (estimators.empty()) throw Error("no estimator to run");
  if (options.init != "truth" && options.init != "perturbed")
    throw Error("unknown --init '" + options.init + "' (truth or perturbed)");
  if (truth.empty())
    throw Error("the dataset has no ground truth (state_groundtruth_estimate0/): the initial "
                "state (--init " + options.init + ") and the errors need it");
  if (options.out_dir.empty()) throw Error("no output folder given");
  if (fs::exists(options.out_dir) && !options.overwrite)
    throw Error(options.out_dir, 0, "exists; pass --overwrite to replace its files");
  for (size_t i = 0; i < estimators.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (estimators[i].name() == estimators[j].name())
        throw Error("estimator " + estimators[i].name() + " is asked for twice");

  fs::create_directories(options.out_dir);
  fs::remove(fs::path(options.out_dir) / "error.txt");  // a stale note of an earlier run
  std::vector<Lane> lanes;
  for (EstimatorRun& run : estimators)
    lanes.push_back({&run,
                     std::make_unique<EstimatorOutput>(
                         (fs::path(options.out_dir) / run.name()).string(), options.overwrite, true),
                     RunMetrics(run.backend, run.lrf_mode, options.eval), 0.0, 0.0, std::nullopt});

  FrameStream stream(source, sensors, options.range_tolerance);
  std::optional<FeatureTracker> tracker;
  if (!stream.yieldsTracks()) tracker.emplace(options.frontend, sensors);

  // The hooks refer to facet_truth: the guard removes them when this function leaves, however.
  std::optional<FacetPlanarityTruth> facet_truth;
  struct HookGuard {
    std::vector<EkfEstimator*> hooked;
    ~HookGuard() {
      for (EkfEstimator* ekf : hooked) ekf->setFacetPlanarityHook({});
    }
  } guard;
  if (options.terrain) {
    facet_truth.emplace(options.terrain, truth, sensors);
    for (EstimatorRun& run : estimators) {
      auto* ekf = dynamic_cast<EkfEstimator*>(run.estimator.get());
      if (!ekf || run.lrf_mode != "facet") continue;
      ekf->setFacetPlanarityHook([&](double t, const std::array<uint64_t, 3>& ids) {
        return facet_truth->planarityError(t, ids);
      });
      guard.hooked.push_back(ekf);
    }
  }

  PipelineResult result;
  bool initialized = false;
  const size_t total = stream.frameCount();
  StreamEvent e;
  while (nextOrStop(stream, &e, lanes, result.frames, options.out_dir)) {
    if (e.kind == StreamEvent::Kind::kImu) {
      if (!initialized) {
        if (!truth.covers(e.imu.t)) {
          ++result.imu_samples_skipped;
          continue;
        }
        const NavState x0 = truth.at(e.imu.t);
        const InitialState prior = options.init == "truth"
                                       ? truthPrior(x0, options.eval.init)
                                       : perturbedPrior(x0, options.eval.init, options.seed);
        for (Lane& lane : lanes) lane.run->estimator->initialize(prior);
        initialized = true;
      }
      for (Lane& lane : lanes) {
        const auto t0 = Clock::now();
        const double cpu0 = threadCpuSeconds();
        lane.run->estimator->addImu(e.imu);
        lane.cpu_s += threadCpuSeconds() - cpu0;
        lane.pending_ms += msSince(t0);
      }
      continue;
    }
    if (!initialized) continue;  // a frame before the first IMU sample with truth

    const StreamFrame& frame = e.frame;
    double frontend_ms = 0.0;
    FrameTracks tracks;
    if (frame.has_image) {
      const auto t0 = Clock::now();
      const double cpu0 = threadCpuSeconds();
      tracks = tracker->track(frame.image, frame.range,
                              options.use_gyro ? frame.R_prev_curr : std::nullopt);
      result.frontend_cpu_seconds += threadCpuSeconds() - cpu0;
      frontend_ms = msSince(t0);
    } else {
      tracks = frame.tracks;
    }
    if (facet_truth) facet_truth->observe(tracks);
    ++result.frames;
    std::string note;
    for (Lane& lane : lanes) {
      Estimator& est = *lane.run->estimator;
      const auto t0 = Clock::now();
      const double cpu0 = threadCpuSeconds();
      const InputStatus input = est.addFrame(tracks);
      lane.cpu_s += threadCpuSeconds() - cpu0;
      const double backend_ms = lane.pending_ms + msSince(t0);
      lane.pending_ms = 0.0;
      const StateEstimate x = est.estimate();
      const EstimatorStatus status = est.status();
      std::optional<StateError> error;
      const bool advanced = !lane.last_t || x.state.t > *lane.last_t;
      if (advanced) lane.last_t = x.state.t;
      if (truth.covers(x.state.t)) {
        error = stateError(truth.at(x.state.t), x);
        if (advanced) lane.metrics.addError(*error);
      } else if (!x.state.p_WI.allFinite() || !x.state.v_WI.allFinite()) {
        lane.metrics.addNonFinite(x.state.t);
      }
      const bool diverged = status.diverged() || (error && !error->finite());
      lane.output->writeFrame(frame.t, x, error, diverged, input.accepted,
                              est.lastFrameDiagnostics(), frontend_ms, backend_ms);
      lane.metrics.addFrame(frontend_ms, backend_ms, !input.accepted);
      char text[96];
      std::snprintf(text, sizeof text, "%s |ev| %.2f%s  ", lane.run->name().c_str(),
                    error ? error->v.norm() : NAN, status.diverged() ? " DIVERGED" : "");
      note += text;
    }
    if (options.progress) options.progress(result.frames, total, note);
  }
  if (!initialized)
    throw Error("the ground truth covers no IMU sample of the dataset: nothing to run");

  if (tracker)
    writeScoreSeries((fs::path(options.out_dir) / "scores.csv").string(), tracker->scores(),
                     options.overwrite);
  for (Lane& lane : lanes) {
    lane.output->close();
    RunSummary s = lane.metrics.finish(lane.run->estimator->status());
    writeSummaryJson((fs::path(lane.output->dir()) / "summary.json").string(), s,
                     options.overwrite);
    result.runs.push_back(std::move(s));
    result.estimator_cpu_seconds.push_back(lane.cpu_s);
  }
  if (result.imu_samples_skipped > 0)
    LOG(INFO) << result.imu_samples_skipped << " IMU samples before the ground truth starts skipped";
  result.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace sirvio

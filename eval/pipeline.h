#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/estimator.h"
#include "core/ground_truth.h"
#include "core/measurement_source.h"
#include "core/sensor_options.h"
#include "eval/eval_options.h"
#include "eval/run_metrics.h"
#include "frontend/frontend_options.h"
#include "sim/terrain/terrain.h"

// One run end to end (sirvio_run's body, docs/eval.md): the front-end runs once over the
// source's images (or the source's FrameTracks are taken as they are), and the same
// FrameTracks and IMU samples feed every estimator, so that their comparison is on identical
// input. Each estimator starts from the same prior, built from the ground truth at the first
// IMU sample the truth covers, and writes its files to OUT/<backend>_<lrf_mode>/
// (eval/result_files.h); the front-end's score series goes to OUT/scores.csv.
namespace sirvio {

struct EstimatorRun {
  std::string backend, lrf_mode;
  std::unique_ptr<Estimator> estimator;
  std::string name() const { return backend + "_" + lrf_mode; }
};

struct PipelineOptions {
  std::string out_dir;
  bool overwrite = false;
  std::string init = "perturbed";  // truth | perturbed
  uint64_t seed = 1;               // the perturbation's draw
  EvalOptions eval;
  FrontendOptions frontend;
  bool use_gyro = true;            // seed KLT and RANSAC with the gyro rotation
  double range_tolerance = 0.005;  // s, an LRF reading this close to an image belongs to it
  // The simulated terrain of the dataset, when known (its sim.yaml): the EKF's facet
  // estimators then report the true facet planarity error (eval/facet_truth.h).
  std::shared_ptr<const sim::Terrain> terrain;
  // Called after every frame with the frames done, the total, and a short status note.
  std::function<void(size_t, size_t, const std::string&)> progress;
};

struct PipelineResult {
  std::vector<RunSummary> runs;  // in the order of the estimators
  size_t frames = 0;
  size_t imu_samples_skipped = 0;  // before the ground truth starts
  double wall_seconds = 0.0;
  // CPU seconds of the calling thread (core/cpu_clock.h) in the front-end's tracking and in
  // each estimator's IMU and frame calls (in the order of the estimators).
  double frontend_cpu_seconds = 0.0;
  std::vector<double> estimator_cpu_seconds;
};

// Throws Error before writing anything when OUT exists without overwrite, the truth is empty,
// an init is unknown, or no estimator is given.
PipelineResult runPipeline(MeasurementSource& source, const SensorOptions& sensors,
                           const GroundTruth& truth, std::vector<EstimatorRun>& estimators,
                           const PipelineOptions& options);

}  // namespace sirvio

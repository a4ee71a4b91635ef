#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/estimator.h"
#include "eval/eval_options.h"
#include "eval/nees_band.h"
#include "eval/state_error.h"

// What one estimator's run comes to (docs/eval.md, summary.json): RMSE per axis, the error
// at the end of the descent, mean NEES per 3-block and the fraction of frames inside the
// single-run χ²(3) band, timings, and the divergence verdict.
//
// Divergence rule (the paper gives no number; the thresholds are eval: settings): a run has
// diverged when (1) the back-end's own status is kDiverged, or (2) an estimate or its error
// is NaN or infinite at some frame, or (3) the velocity error norm at the last frame exceeds
// eval.divergence_final_velocity_error (5 m/s by default).
namespace sirvio {

struct RunSummary {
  std::string backend, lrf_mode;
  size_t frames = 0;         // frames with an estimate compared against the truth
  size_t frames_given = 0;   // frames handed to the back-end
  size_t frames_refused = 0;
  bool has_truth = false;
  Eigen::Vector3d rmse_p = Eigen::Vector3d::Zero(), rmse_v = Eigen::Vector3d::Zero(),
                  rmse_theta = Eigen::Vector3d::Zero();
  StateError final_error;  // at the last frame
  double mean_nees_p = 0.0, mean_nees_v = 0.0, mean_nees_theta = 0.0;
  double in_band_p = 0.0, in_band_v = 0.0, in_band_theta = 0.0;  // fractions of frames
  NeesBand band;
  bool diverged = false;
  std::string divergence_reason;  // empty unless diverged
  double frontend_ms_median = 0.0, frontend_ms_p95 = 0.0;
  double backend_ms_median = 0.0, backend_ms_p95 = 0.0;
  double frames_per_second = 0.0;  // frames / (front-end + back-end time)
};

class RunMetrics {
 public:
  RunMetrics(std::string backend, std::string lrf_mode, const EvalOptions& options);

  // One frame handed to the back-end: its timings, whether it was refused, and its error
  // against the truth when there is one.
  void addFrame(double frontend_ms, double backend_ms, bool refused);
  void addError(const StateError& error);
  // A non-finite estimate seen without truth to compare against.
  void addNonFinite(double t);

  RunSummary finish(const EstimatorStatus& status) const;

 private:
  EvalOptions options_;
  RunSummary base_;
  std::vector<StateError> errors_;
  std::vector<double> frontend_ms_, backend_ms_;
  bool non_finite_ = false;
  double non_finite_t_ = 0.0;
};

// The q-quantile (0..1) of values by linear interpolation between order statistics; NaN for
// none.
double quantile(std::vector<double> values, double q);

}  // namespace sirvio

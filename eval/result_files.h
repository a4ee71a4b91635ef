#pragma once

#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "core/estimator.h"
#include "core/trajectory_io.h"
#include "eval/run_metrics.h"
#include "eval/state_error.h"

// The files of one estimator's run, OUT/<backend>_<lrf_mode>/ (docs/eval.md is their
// contract):
//   estimate.csv     EstimateCsvWriter: t, p, v, q, biases, covariance diagonal
//   trajectory.tum   t x y z qx qy qz qw (evo, rpg_trajectory_evaluation)
//   errors.csv       t,ep_x,ep_y,ep_z,ev_x,ev_y,ev_z,eth_x,eth_y,eth_z,nees_p,nees_v,nees_th,status
//                    (only with ground truth)
//   diagnostics.csv  t,frontend_ms,backend_ms,accepted, then the back-end's own
//                    lastFrameDiagnostics() names, one row per frame given
//   summary.json     the RunSummary
// Every file is refused if it exists, unless overwrite.
namespace sirvio {

inline const char* kErrorsHeader =
    "t,ep_x,ep_y,ep_z,ev_x,ev_y,ev_z,eth_x,eth_y,eth_z,nees_p,nees_v,nees_th,status";

class EstimatorOutput {
 public:
  EstimatorOutput(const std::string& dir, bool overwrite, bool with_errors);

  // One frame handed to the back-end. The estimate is written when its time has advanced
  // (a refused frame leaves it where it was); `error` with it when there is truth.
  void writeFrame(double t, const StateEstimate& estimate, const std::optional<StateError>& error,
                  bool diverged, bool accepted, const FrameDiagnostics& diagnostics,
                  double frontend_ms, double backend_ms);
  void close();

  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  bool overwrite_;
  EstimateCsvWriter estimate_;
  TumTrajectoryWriter tum_;
  std::ofstream errors_, diagnostics_;
  std::vector<std::string> diagnostic_names_;
  bool with_errors_;
  bool has_last_ = false;
  double last_t_ = 0.0;
};

// summary.json of one run.
void writeSummaryJson(const std::string& path, const RunSummary& summary, bool overwrite);
std::string summaryJson(const RunSummary& summary);

// The table sirvio_run prints over all estimators of a run.
std::string summaryTable(const std::vector<RunSummary>& runs);

}  // namespace sirvio

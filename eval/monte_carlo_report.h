#pragma once

#include <string>
#include <vector>

// `sirvio_mc report DIR` (docs/eval.md "Monte Carlo"): from the runs on disk alone, so that a
// merged and an unsharded Monte Carlo report alike.
//   DIR/summary.csv   estimator,runs,diverged,final_vel_err_mean,final_vel_err_std,
//                     final_vel_err_max,vel_rmse_mean,nees_v_mean,nees_v_in_band,ms_per_frame
//   DIR/summary.md    the same as a table, the time split (simulation, front-end, each
//                     estimator) per frame and per run, and every diverged run with its reason
//   DIR/nees_v.csv    t, then per estimator the run-averaged velocity NEES and its band
//
// Definitions. final_vel_err: |v_true − v̂| at the last frame of a run; its mean, std
// (sample, N−1) and max are over the runs where it is finite (a NaN estimate counts as
// diverged). vel_rmse: sqrt(mean_t |e_v|²) per run, averaged over runs. The run-averaged NEES
// at frame j is (1/N) Σ_runs nees_v (frames matched by index: every run of a Monte Carlo has
// the same frame times); nees_v_mean is its mean over the frames where it is finite, and
// nees_v_in_band the fraction of frames where it lies in the two-sided χ²(3N)/N band of
// eval.band_probability (a non-finite average is outside). ms_per_frame: the estimator's own
// time (IMU propagation plus frame update) per frame, averaged over runs.
namespace sirvio {

struct EstimatorMonteCarloSummary {
  std::string estimator;
  size_t runs = 0, diverged = 0;
  double final_vel_err_mean = 0.0, final_vel_err_std = 0.0, final_vel_err_max = 0.0;
  double vel_rmse_mean = 0.0, nees_v_mean = 0.0, nees_v_in_band = 0.0, ms_per_frame = 0.0;
  std::vector<std::string> divergences;  // "run k: reason"
};

inline const char* kMonteCarloSummaryHeader =
    "estimator,runs,diverged,final_vel_err_mean,final_vel_err_std,final_vel_err_max,"
    "vel_rmse_mean,nees_v_mean,nees_v_in_band,ms_per_frame";

// Writes the three files (replacing earlier reports) and returns the rows. Error naming the
// run when one is missing or corrupt.
std::vector<EstimatorMonteCarloSummary> writeMonteCarloReport(const std::string& dir);

}  // namespace sirvio

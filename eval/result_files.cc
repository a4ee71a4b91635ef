#include "eval/result_files.h"

#include <glog/logging.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/csv.h"
#include "core/error.h"

namespace sirvio {

namespace fs = std::filesystem;

namespace {

std::string path(const std::string& dir, const char* name) { return (fs::path(dir) / name).string(); }

// JSON has no NaN: a number that is not finite is null.
std::string jsonNumber(double v) { return std::isfinite(v) ? csv::formatDouble(v) : "null"; }
std::string jsonVector(const Eigen::Vector3d& v) {
  return "[" + jsonNumber(v.x()) + ", " + jsonNumber(v.y()) + ", " + jsonNumber(v.z()) + "]";
}
std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out + "\"";
}

}  // namespace

EstimatorOutput::EstimatorOutput(const std::string& dir, bool overwrite, bool with_errors)
    : dir_(dir),
      overwrite_(overwrite),
      estimate_((fs::create_directories(dir), path(dir, "estimate.csv")), overwrite),
      tum_(path(dir, "trajectory.tum"), overwrite),
      with_errors_(with_errors) {
  if (with_errors_) {
    csv::openOutput(path(dir, "errors.csv"), overwrite, errors_);
    errors_ << kErrorsHeader << '\n';
  }
  csv::openOutput(path(dir, "diagnostics.csv"), overwrite, diagnostics_);
}

void EstimatorOutput::writeFrame(double t, const StateEstimate& estimate,
                                 const std::optional<StateError>& error, bool diverged,
                                 bool accepted, const FrameDiagnostics& diagnostics,
                                 double frontend_ms, double backend_ms) {
  // The back-end's names are fixed per run (core/estimator.h); its own "t" is ours already.
  if (diagnostic_names_.empty() && !diagnostics.empty()) {
    diagnostics_ << "t,frontend_ms,backend_ms,accepted";
    for (const auto& [name, value] : diagnostics) {
      if (name == "t") continue;
      diagnostic_names_.push_back(name);
      diagnostics_ << ',' << name;
    }
    diagnostics_ << '\n';
  }
  diagnostics_ << csv::formatDouble(t) << ',' << csv::formatDouble(frontend_ms) << ','
               << csv::formatDouble(backend_ms) << ',' << (accepted ? 1 : 0);
  size_t k = 0;
  for (const auto& [name, value] : diagnostics) {
    if (name == "t") continue;
    if (k >= diagnostic_names_.size() || diagnostic_names_[k] != name) {
      LOG(WARNING) << "diagnostics at t = " << t << " do not have the first frame's names ("
                   << name << "); row cut short";
      break;
    }
    diagnostics_ << ',' << csv::formatDouble(value);
    ++k;
  }
  for (; k < diagnostic_names_.size(); ++k) diagnostics_ << ",nan";
  diagnostics_ << '\n';

  const double te = estimate.state.t;
  if (has_last_ && !(te > last_t_)) return;
  has_last_ = true;
  last_t_ = te;
  estimate_.write(estimate);
  tum_.write(estimate.state);
  if (with_errors_ && error) {
    const StateError& e = *error;
    errors_ << csv::formatDouble(e.t);
    for (const Eigen::Vector3d* v : {&e.p, &e.v, &e.theta})
      for (int i = 0; i < 3; ++i) errors_ << ',' << csv::formatDouble((*v)[i]);
    errors_ << ',' << csv::formatDouble(e.nees_p) << ',' << csv::formatDouble(e.nees_v) << ','
            << csv::formatDouble(e.nees_theta) << ',' << (diverged ? "diverged" : "ok") << '\n';
  }
}

void EstimatorOutput::close() {
  estimate_.close();
  tum_.close();
  if (with_errors_) csv::closeOutput(path(dir_, "errors.csv"), errors_);
  csv::closeOutput(path(dir_, "diagnostics.csv"), diagnostics_);
}

std::string summaryJson(const RunSummary& s) {
  std::ostringstream j;
  const StateError& f = s.final_error;
  j << "{\n"
    << "  \"backend\": " << jsonString(s.backend) << ",\n"
    << "  \"lrf_mode\": " << jsonString(s.lrf_mode) << ",\n"
    << "  \"frames\": " << s.frames_given << ",\n"
    << "  \"frames_refused\": " << s.frames_refused << ",\n"
    << "  \"frames_with_truth\": " << s.frames << ",\n"
    << "  \"rmse_velocity\": " << jsonVector(s.rmse_v) << ",\n"
    << "  \"rmse_position\": " << jsonVector(s.rmse_p) << ",\n"
    << "  \"rmse_attitude\": " << jsonVector(s.rmse_theta) << ",\n"
    << "  \"final_t\": " << jsonNumber(s.has_truth ? f.t : NAN) << ",\n"
    << "  \"final_velocity_error\": " << jsonVector(s.has_truth ? f.v : Eigen::Vector3d::Constant(NAN)) << ",\n"
    << "  \"final_velocity_error_norm\": " << jsonNumber(s.has_truth ? f.v.norm() : NAN) << ",\n"
    << "  \"final_position_error\": " << jsonVector(s.has_truth ? f.p : Eigen::Vector3d::Constant(NAN)) << ",\n"
    << "  \"final_position_error_norm\": " << jsonNumber(s.has_truth ? f.p.norm() : NAN) << ",\n"
    << "  \"final_attitude_error\": " << jsonVector(s.has_truth ? f.theta : Eigen::Vector3d::Constant(NAN)) << ",\n"
    << "  \"mean_nees\": {\"p\": " << jsonNumber(s.mean_nees_p) << ", \"v\": " << jsonNumber(s.mean_nees_v)
    << ", \"theta\": " << jsonNumber(s.mean_nees_theta) << "},\n"
    << "  \"nees_band\": [" << jsonNumber(s.band.lower) << ", " << jsonNumber(s.band.upper) << "],\n"
    << "  \"fraction_in_band\": {\"p\": " << jsonNumber(s.in_band_p) << ", \"v\": "
    << jsonNumber(s.in_band_v) << ", \"theta\": " << jsonNumber(s.in_band_theta) << "},\n"
    << "  \"diverged\": " << (s.diverged ? "true" : "false") << ",\n"
    << "  \"divergence_reason\": " << jsonString(s.divergence_reason) << ",\n"
    << "  \"frontend_ms\": {\"median\": " << jsonNumber(s.frontend_ms_median) << ", \"p95\": "
    << jsonNumber(s.frontend_ms_p95) << "},\n"
    << "  \"backend_ms\": {\"median\": " << jsonNumber(s.backend_ms_median) << ", \"p95\": "
    << jsonNumber(s.backend_ms_p95) << "},\n"
    << "  \"frames_per_second\": " << jsonNumber(s.frames_per_second) << "\n"
    << "}\n";
  return j.str();
}

void writeSummaryJson(const std::string& file, const RunSummary& s, bool overwrite) {
  std::ofstream out;
  csv::openOutput(file, overwrite, out);
  out << summaryJson(s);
  csv::closeOutput(file, out);
}

std::string summaryTable(const std::vector<RunSummary>& runs) {
  std::ostringstream t;
  char line[400];
  std::snprintf(line, sizeof line, "%-22s %6s %21s %8s %8s %8s %7s %7s %7s %8s %8s  %s\n",
                "estimator", "frames", "RMSE v x/y/z [m/s]", "|ev| end", "|ep| end",
                "NEES v", "in band", "fe ms", "be ms", "frames/s", "status", "");
  t << line;
  for (const RunSummary& s : runs) {
    const std::string name = s.backend + "_" + s.lrf_mode;
    std::snprintf(line, sizeof line,
                  "%-22s %6zu %6.2f/%6.2f/%6.2f  %8.3f %8.1f %8.2f %6.0f%% %7.1f %7.1f %8.1f %8s  %s\n",
                  name.c_str(), s.frames_given, s.rmse_v.x(), s.rmse_v.y(), s.rmse_v.z(),
                  s.has_truth ? s.final_error.v.norm() : NAN,
                  s.has_truth ? s.final_error.p.norm() : NAN, s.mean_nees_v, 100.0 * s.in_band_v,
                  s.frontend_ms_median, s.backend_ms_median, s.frames_per_second,
                  s.diverged ? "DIVERGED" : "ok", s.divergence_reason.c_str());
    t << line;
  }
  return t.str();
}

}  // namespace sirvio

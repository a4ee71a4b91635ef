#include "eval/run_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace sirvio {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double pos = q * (values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - lo) * (values[hi] - values[lo]);
}

RunMetrics::RunMetrics(std::string backend, std::string lrf_mode, const EvalOptions& options)
    : options_(options) {
  base_.backend = std::move(backend);
  base_.lrf_mode = std::move(lrf_mode);
  base_.band = neesBand(3, 1, options.band_probability);
}

void RunMetrics::addFrame(double frontend_ms, double backend_ms, bool refused) {
  frontend_ms_.push_back(frontend_ms);
  backend_ms_.push_back(backend_ms);
  ++base_.frames_given;
  base_.frames_refused += refused;
}

void RunMetrics::addError(const StateError& error) { errors_.push_back(error); }

void RunMetrics::addNonFinite(double t) {
  if (!non_finite_) non_finite_t_ = t;
  non_finite_ = true;
}

RunSummary RunMetrics::finish(const EstimatorStatus& status) const {
  RunSummary s = base_;
  s.frames = errors_.size();
  s.has_truth = !errors_.empty();
  Eigen::Vector3d sp = Eigen::Vector3d::Zero(), sv = sp, st = sp;
  double np = 0.0, nv = 0.0, nt = 0.0;
  size_t finite = 0, bp = 0, bv = 0, bt = 0;
  const StateError* first_bad = nullptr;
  for (const StateError& e : errors_) {
    if (!e.finite()) {
      if (!first_bad) first_bad = &e;
      continue;
    }
    ++finite;
    sp += e.p.cwiseAbs2();
    sv += e.v.cwiseAbs2();
    st += e.theta.cwiseAbs2();
    np += e.nees_p;
    nv += e.nees_v;
    nt += e.nees_theta;
    bp += s.band.contains(e.nees_p);
    bv += s.band.contains(e.nees_v);
    bt += s.band.contains(e.nees_theta);
  }
  const double n = static_cast<double>(finite);
  if (finite > 0) {
    s.rmse_p = (sp / n).cwiseSqrt();
    s.rmse_v = (sv / n).cwiseSqrt();
    s.rmse_theta = (st / n).cwiseSqrt();
    s.mean_nees_p = np / n;
    s.mean_nees_v = nv / n;
    s.mean_nees_theta = nt / n;
  } else {
    s.rmse_p = s.rmse_v = s.rmse_theta = Eigen::Vector3d::Constant(kNaN);
    s.mean_nees_p = s.mean_nees_v = s.mean_nees_theta = kNaN;
  }
  // Fractions over every compared frame: a NaN frame is outside the band.
  const double all = static_cast<double>(errors_.size());
  s.in_band_p = all > 0 ? bp / all : kNaN;
  s.in_band_v = all > 0 ? bv / all : kNaN;
  s.in_band_theta = all > 0 ? bt / all : kNaN;
  if (!errors_.empty()) s.final_error = errors_.back();

  char why[200];
  if (status.diverged()) {
    s.diverged = true;
    std::snprintf(why, sizeof why, "back-end: %s (t = %.3f s)", status.reason.c_str(), status.t);
    s.divergence_reason = why;
  } else if (first_bad || non_finite_) {
    s.diverged = true;
    std::snprintf(why, sizeof why, "non-finite estimate or error at t = %.3f s",
                  first_bad ? first_bad->t : non_finite_t_);
    s.divergence_reason = why;
  } else if (!errors_.empty() &&
             s.final_error.v.norm() > options_.divergence_final_velocity_error) {
    s.diverged = true;
    std::snprintf(why, sizeof why, "final velocity error %.2f m/s > %.2f m/s",
                  s.final_error.v.norm(), options_.divergence_final_velocity_error);
    s.divergence_reason = why;
  }

  s.frontend_ms_median = quantile(frontend_ms_, 0.5);
  s.frontend_ms_p95 = quantile(frontend_ms_, 0.95);
  s.backend_ms_median = quantile(backend_ms_, 0.5);
  s.backend_ms_p95 = quantile(backend_ms_, 0.95);
  double total_ms = 0.0;
  for (size_t i = 0; i < frontend_ms_.size(); ++i) total_ms += frontend_ms_[i] + backend_ms_[i];
  s.frames_per_second = total_ms > 0.0 ? 1000.0 * frontend_ms_.size() / total_ms : kNaN;
  return s;
}

}  // namespace sirvio

#include "eval/monte_carlo_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/config.h"
#include "core/csv.h"
#include "core/error.h"
#include "eval/eval_options.h"
#include "eval/monte_carlo.h"
#include "eval/nees_band.h"

namespace sirvio {

namespace fs = std::filesystem;

namespace {

struct RunRow {
  bool diverged = false;
  double final_vel_err = 0.0, vel_rmse = 0.0, sim_ms = 0.0, frontend_ms = 0.0, backend_ms = 0.0;
  std::string reason;
};

// The row of `estimator` in DIR/runs/<k>/run.csv.
RunRow readRunRow(const std::string& dir, size_t k, const std::string& estimator) {
  const std::string path = (fs::path(runDir(dir, k)) / "run.csv").string();
  csv::Reader r(path);
  bool header = true;
  while (r.next()) {
    if (header) {
      header = false;
      continue;
    }
    if (r.columns() != 10) r.fail("expected 10 columns");
    if (r.field(0) != estimator) continue;
    RunRow row;
    row.diverged = r.int64At(1, "diverged") != 0;
    row.final_vel_err = r.anyDoubleAt(2, "final_vel_err");
    row.vel_rmse = r.anyDoubleAt(3, "vel_rmse");
    row.sim_ms = r.doubleAt(6, "sim_ms_per_frame");
    row.frontend_ms = r.doubleAt(7, "frontend_ms_per_frame");
    row.backend_ms = r.doubleAt(8, "backend_ms_per_frame");
    row.reason = std::string(r.field(9));
    return row;
  }
  throw Error(path, 0, "has no row for estimator " + estimator + ": a corrupt run");
}

// (t, nees_v) of every frame of DIR/runs/<k>/<estimator>/errors.csv.
std::vector<std::pair<double, double>> readNeesV(const std::string& dir, size_t k,
                                                 const std::string& estimator) {
  const std::string path = (fs::path(runDir(dir, k)) / estimator / "errors.csv").string();
  if (!fs::exists(path)) throw Error(path, 0, "missing: a corrupt run");
  csv::Reader r(path);
  std::vector<std::pair<double, double>> out;
  bool header = true;
  while (r.next()) {
    if (header) {
      header = false;
      continue;
    }
    r.expectColumns(14);
    out.emplace_back(r.doubleAt(0, "t"), r.anyDoubleAt(11, "nees_v"));
  }
  return out;
}

// The columns of every run's cpu_seconds.csv (name, value per run), in the file's order;
// empty when a run has none (made before the file existed).
std::vector<std::pair<std::string, std::vector<double>>> readCpuSeconds(const std::string& dir,
                                                                        size_t runs) {
  std::vector<std::pair<std::string, std::vector<double>>> columns;
  for (size_t k = 0; k < runs; ++k) {
    const std::string path = (fs::path(runDir(dir, k)) / kCpuFile).string();
    if (!fs::exists(path)) return {};
    csv::Reader r(path);
    if (!r.next()) r.fail("empty");
    std::vector<std::string> names;
    for (size_t i = 0; i < r.columns(); ++i) names.emplace_back(r.field(i));
    if (!r.next()) r.fail("has no values");
    r.expectColumns(names.size());
    if (columns.empty())
      for (const auto& name : names) columns.push_back({name, {}});
    if (names.size() != columns.size()) r.fail("has other columns than run 0's");
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] != columns[i].first) r.fail("has other columns than run 0's");
      columns[i].second.push_back(r.doubleAt(i, names[i].c_str()));
    }
  }
  return columns;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}

}  // namespace

std::vector<EstimatorMonteCarloSummary> writeMonteCarloReport(const std::string& dir) {
  const MonteCarloSpec spec = MonteCarloSpec::read(dir);
  EvalOptions eval;
  ConfigFile::fromString(spec.config_yaml, (fs::path(dir) / "config.yaml").string())
      .read("eval", eval);
  for (size_t k = 0; k < spec.runs; ++k)
    if (!runComplete(dir, k))
      throw Error(runDir(dir, k), 0,
                  "missing: the Monte Carlo is not finished (resume it, or merge its shards)");
  const size_t n = spec.runs;
  const NeesBand band = neesBand(3, static_cast<int>(n), eval.band_probability);

  std::vector<EstimatorMonteCarloSummary> rows;
  std::vector<std::vector<double>> averages;  // per estimator, per frame
  std::vector<std::vector<size_t>> counts;     // runs averaged at each frame
  std::vector<std::vector<double>> frame_times;
  std::vector<double> times;
  double sim_ms = 0.0, frontend_ms = 0.0;
  for (const auto& name : spec.estimators) {
    EstimatorMonteCarloSummary s;
    s.estimator = name;
    s.runs = n;
    std::vector<double> finals, rmses, ms;
    // Frames keyed by their time in ms: a run that stops early (a diverged back-end
    // refuses frames) is left out of the later averages instead of cutting them off.
    std::map<int64_t, std::pair<double, size_t>> by_time;  // sum of NEES_v, runs
    for (size_t k = 0; k < n; ++k) {
      const RunRow row = readRunRow(dir, k, name);
      if (row.diverged) {
        ++s.diverged;
        s.divergences.push_back("run " + std::to_string(k) + ": " + row.reason);
      }
      if (std::isfinite(row.final_vel_err)) finals.push_back(row.final_vel_err);
      if (std::isfinite(row.vel_rmse)) rmses.push_back(row.vel_rmse);
      ms.push_back(row.backend_ms);
      sim_ms += row.sim_ms / (n * spec.estimators.size());
      frontend_ms += row.frontend_ms / (n * spec.estimators.size());
      for (const auto& [t, nees] : readNeesV(dir, k, name)) {
        auto& cell = by_time[std::llround(t * 1e3)];
        cell.first += nees;
        ++cell.second;
      }
    }
    std::vector<double> sum, frame_t;
    std::vector<size_t> count;
    size_t in_band = 0, finite = 0;
    double nees_sum = 0.0;
    std::map<size_t, NeesBand> bands;
    if (times.empty())
      for (const auto& [ms_key, cell] : by_time) times.push_back(ms_key / 1e3);
    for (const auto& [ms_key, cell] : by_time) {
      const double a = cell.first / cell.second;
      auto it = bands.find(cell.second);
      if (it == bands.end())
        it = bands.emplace(cell.second, neesBand(3, static_cast<int>(cell.second),
                                                 eval.band_probability)).first;
      if (std::isfinite(a)) {
        ++finite;
        nees_sum += a;
      }
      in_band += it->second.contains(a);
      sum.push_back(a);
      count.push_back(cell.second);
      frame_t.push_back(ms_key / 1e3);
    }
    const size_t frames = sum.size();
    s.final_vel_err_mean = mean(finals);
    double var = 0.0;
    for (double f : finals) var += (f - s.final_vel_err_mean) * (f - s.final_vel_err_mean);
    s.final_vel_err_std = finals.size() > 1 ? std::sqrt(var / (finals.size() - 1)) : NAN;
    s.final_vel_err_max = finals.empty() ? NAN : *std::max_element(finals.begin(), finals.end());
    s.vel_rmse_mean = mean(rmses);
    s.nees_v_mean = finite ? nees_sum / finite : NAN;
    s.nees_v_in_band = frames ? static_cast<double>(in_band) / frames : NAN;
    s.ms_per_frame = mean(ms);
    rows.push_back(s);
    averages.push_back(std::move(sum));
    counts.push_back(std::move(count));
    frame_times.push_back(std::move(frame_t));
  }

  const fs::path out(dir);
  {
    std::ofstream f;
    csv::openOutput((out / "summary.csv").string(), true, f);
    f << kMonteCarloSummaryHeader << "\n";
    for (const auto& s : rows)
      f << s.estimator << "," << s.runs << "," << s.diverged << ","
        << csv::formatDouble(s.final_vel_err_mean) << "," << csv::formatDouble(s.final_vel_err_std)
        << "," << csv::formatDouble(s.final_vel_err_max) << "," << csv::formatDouble(s.vel_rmse_mean)
        << "," << csv::formatDouble(s.nees_v_mean) << "," << csv::formatDouble(s.nees_v_in_band)
        << "," << csv::formatDouble(s.ms_per_frame) << "\n";
    csv::closeOutput((out / "summary.csv").string(), f);
  }
  {
    std::ofstream f;
    csv::openOutput((out / "nees_v.csv").string(), true, f);
    f << "estimator,t,runs,nees_v,band_lower,band_upper\n";
    for (size_t i = 0; i < rows.size(); ++i)
      for (size_t j = 0; j < averages[i].size(); ++j) {
        const NeesBand b = neesBand(3, static_cast<int>(counts[i][j]), eval.band_probability);
        f << rows[i].estimator << "," << csv::formatDouble(frame_times[i][j]) << ","
          << counts[i][j] << "," << csv::formatDouble(averages[i][j]) << ","
          << csv::formatDouble(b.lower) << "," << csv::formatDouble(b.upper) << "\n";
      }
    csv::closeOutput((out / "nees_v.csv").string(), f);
  }
  {
    std::ofstream f;
    csv::openOutput((out / "summary.md").string(), true, f);
    char line[512];
    f << "# Monte Carlo: " << n << " runs, seed " << spec.seed << ", " << spec.mode
      << " mode\n\n"
      << "| estimator | runs | diverged | final \\|e_v\\| mean | std | max | RMSE \\|e_v\\| mean | "
         "NEES_v mean | NEES_v in band | ms/frame |\n"
      << "|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& s : rows) {
      std::snprintf(line, sizeof line,
                    "| %s | %zu | %zu | %.3f | %.3f | %.3f | %.3f | %.2f | %.2f | %.2f |\n",
                    s.estimator.c_str(), s.runs, s.diverged, s.final_vel_err_mean,
                    s.final_vel_err_std, s.final_vel_err_max, s.vel_rmse_mean, s.nees_v_mean,
                    s.nees_v_in_band, s.ms_per_frame);
      f << line;
    }
    const double frames = times.empty() ? 0.0 : static_cast<double>(times.size());
    std::snprintf(line, sizeof line,
                  "\nVelocity errors in m/s (final: at the last frame, over runs where finite). "
                  "NEES band (%.0f %%, chi2(3N)/N, N = %zu): [%.3f, %.3f].\n\n"
                  "## Time per run (%.0f frames)\n\n| part | ms/frame | s/run |\n|---|---|---|\n"
                  "| simulation (%s) | %.2f | %.2f |\n| front-end | %.2f | %.2f |\n",
                  100.0 * eval.band_probability, n, band.lower, band.upper, frames,
                  spec.mode == "images" ? "rendering, IMU, LRF" : "feature tracks, IMU, LRF",
                  sim_ms, sim_ms * frames / 1e3, frontend_ms, frontend_ms * frames / 1e3);
    f << line;
    double total = sim_ms + frontend_ms;
    for (const auto& s : rows) {
      std::snprintf(line, sizeof line, "| %s | %.2f | %.2f |\n", s.estimator.c_str(),
                    s.ms_per_frame, s.ms_per_frame * frames / 1e3);
      f << line;
      total += s.ms_per_frame;
    }
    std::snprintf(line, sizeof line,
                  "| **total** | %.2f | %.2f |\n\nWall-clock times, measured part by part in "
                  "the run's thread (they include any time the machine gave to other "
                  "processes). At %.1f s per run, %zu runs take %.2f h in one thread, %.2f h "
                  "in two on two free cores.\n",
                  total, total * frames / 1e3, total * frames / 1e3, n,
                  total * frames * n / 3.6e6, total * frames * n / 7.2e6);
    f << line;
    const auto cpu = readCpuSeconds(dir, n);
    if (!cpu.empty()) {
      f << "\n## CPU seconds per run\n\n"
           "CPU time of each run's thread by stage (CLOCK_THREAD_CPUTIME_ID, so "
           "independent of the load; sim.render.threads = 1 and sliding.num_threads = 1 keep "
           "all of a run on its thread). render: the renderer and image noise; sim: the rest "
           "of the simulation (trajectory, IMU, LRF, feature tracks); other: ground truth, "
           "metrics and result files.\n\n| stage | mean s/run | max s/run | share |\n"
           "|---|---|---|---|\n";
      const auto total_it = std::find_if(cpu.begin(), cpu.end(),
                                         [](const auto& c) { return c.first == "total_s"; });
      if (total_it == cpu.end())
        throw Error((fs::path(runDir(dir, 0)) / kCpuFile).string(), 0, "has no total_s column");
      const double total = mean(total_it->second);
      for (const auto& [name, values] : cpu) {
        std::snprintf(line, sizeof line, "| %s | %.2f | %.2f | %.1f %% |\n", name.c_str(),
                      mean(values), *std::max_element(values.begin(), values.end()),
                      100.0 * mean(values) / total);
        f << line;
      }
      std::snprintf(line, sizeof line,
                    "\nAt %.1f CPU s per run, %zu runs take %.2f h on one core, %.2f h with "
                    "--threads 2 on two free cores.\n",
                    total, n, total * n / 3600.0, total * n / 7200.0);
      f << line;
    }
    f << "\n## Diverged runs\n\n";
    bool any = false;
    for (const auto& s : rows)
      for (const auto& d : s.divergences) {
        f << "- " << s.estimator << ", " << d << "\n";
        any = true;
      }
    if (!any) f << "None.\n";
    csv::closeOutput((out / "summary.md").string(), f);
  }
  return rows;
}

}  // namespace sirvio

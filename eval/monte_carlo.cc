#include "eval/monte_carlo.h"

#include <glog/logging.h>
#include <yaml-cpp/yaml.h>

#include <opencv2/core/utility.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "core/cpu_clock.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/ground_truth.h"
#include "core/time.h"
#include "eval/estimator_factory.h"
#include "eval/pipeline.h"
#include "eval/timed_source.h"
#include "sim/dataset_generator.h"
#include "sim/simulation.h"
#include "sim/sensors/simulation_seeds.h"
#include "sim/simulation_source.h"
#include "sim/terrain/terrain_factory.h"

namespace sirvio {

namespace fs = std::filesystem;

namespace {

constexpr const char* kManifestFirstLine = "sirvio_mc 1";
constexpr const char* kRunHeader =
    "estimator,diverged,final_vel_err,vel_rmse,nees_v_mean,frames,sim_ms_per_frame,"
    "frontend_ms_per_frame,backend_ms_per_frame,divergence_reason";

std::string readText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path, 0, "cannot be read");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void writeText(const std::string& path, const std::string& text) {
  std::ofstream out;
  csv::openOutput(path, false, out);
  out << text;
  csv::closeOutput(path, out);
}

std::string joined(const std::vector<std::string>& names, const char* sep = ",") {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : sep) + n;
  return out;
}

// Mean frontend_ms and backend_ms of a diagnostics.csv (its columns 1 and 2).
std::pair<double, double> meanTimings(const std::string& path) {
  csv::Reader r(path);
  double frontend = 0.0, backend = 0.0;
  size_t n = 0;
  bool header = true;
  while (r.next()) {
    if (header) {
      header = false;
      continue;
    }
    frontend += r.doubleAt(1, "frontend_ms");
    backend += r.doubleAt(2, "backend_ms");
    ++n;
  }
  return n ? std::make_pair(frontend / n, backend / n) : std::make_pair(0.0, 0.0);
}

// The ground truth of a simulated run at the IMU's ticks (the times its samples carry), from
// the trajectory itself, so that no second pass over the stream is needed. The errors use
// p, v and R only; the biases are the simulator's initial ones, which is what the prior
// takes at the first sample.
GroundTruth simulatedTruth(const sim::SimulationStream& stream) {
  std::vector<NavState> states;
  states.reserve(stream.imuCount());
  const double rate = stream.sensors().imu.rate_hz;
  for (size_t k = 0; k < stream.imuCount(); ++k) {
    NavState s = stream.groundTruth(
        toSeconds(std::llround(static_cast<double>(k) * 1e9 / rate)));
    s.b_g = stream.options().noise.initial_gyro_bias;
    s.b_a = stream.options().noise.initial_accel_bias;
    states.push_back(s);
  }
  return GroundTruth(std::move(states), "sim");
}

struct RunContext {
  const MonteCarloSpec* spec;
  const MonteCarloOptions* options;
  ConfigFile config;
  SensorOptions sensors;
  sim::SimOptions sim;
  PipelineOptions pipeline;
  std::shared_ptr<const sim::Terrain> terrain;
};

// One run k: simulate, track once, feed every estimator, write run.csv and run.log, rename.
// Returns its log line.
std::string runOne(const RunContext& c, size_t k) {
  const double cpu_start = threadCpuSeconds();
  const std::string dir = c.options->out_dir;
  const fs::path partial = fs::path(dir) / "runs" / (".partial-" + std::to_string(k));
  if (fs::exists(partial)) fs::remove_all(partial);
  fs::create_directories(partial);
  const uint64_t descent = descentSeed(c.spec->seed, k), init = initSeed(c.spec->seed, k);

  if (c.options->keep_datasets) {
    sim::SimulationStream copy(c.sim, c.sensors, descent, c.terrain);
    sim::generateDataset(copy, descent, (partial / "dataset").string(), false);
  }
  sim::SimulationStream stream(c.sim, c.sensors, descent, c.terrain);
  const GroundTruth truth = simulatedTruth(stream);
  sim::SimulationSource sim_source(stream);
  TimedSource source(sim_source);

  std::vector<EstimatorRun> estimators;
  for (const auto& name : c.spec->estimators) {
    const auto [backend, mode] = splitEstimatorName(name);
    estimators.push_back({backend, mode, makeEstimator(backend, mode, c.config, c.sensors)});
  }
  PipelineOptions options = c.pipeline;
  options.out_dir = (partial / "out").string();
  options.overwrite = false;
  options.init = "perturbed";
  options.seed = init;
  options.terrain = c.terrain;  // the facet estimators' true planarity error (Fig. 8)
  const PipelineResult result = runPipeline(source, c.sensors, truth, estimators, options);
  // runPipeline wants a folder of its own; its contents become the run's.
  for (const auto& entry : fs::directory_iterator(partial / "out"))
    fs::rename(entry.path(), partial / entry.path().filename());
  fs::remove(partial / "out");

  const double frames = std::max<size_t>(result.frames, 1);
  std::ostringstream table, log;
  table << kRunHeader << "\n";
  log << "run " << k << " (descent seed " << descent << ", init seed " << init << ", "
      << result.frames << " frames, " << stream.duration() << " s):";
  bool any_diverged = false;
  for (const RunSummary& s : result.runs) {
    const std::string name = s.backend + "_" + s.lrf_mode;
    const auto [frontend_ms, backend_ms] = meanTimings((partial / name / "diagnostics.csv").string());
    std::string reason = s.divergence_reason;
    for (char& ch : reason)
      if (ch == ',' || ch == '\n') ch = ';';
    table << name << "," << (s.diverged ? 1 : 0) << "," << csv::formatDouble(s.final_error.v.norm())
          << "," << csv::formatDouble(s.rmse_v.norm()) << "," << csv::formatDouble(s.mean_nees_v)
          << "," << s.frames << "," << csv::formatDouble(1e3 * source.seconds() / frames) << ","
          << csv::formatDouble(frontend_ms) << "," << csv::formatDouble(backend_ms) << ","
          << reason << "\n";
    if (s.diverged) {
      log << " " << name << " DIVERGED (" << s.divergence_reason << ");";
      any_diverged = true;
    }
  }
  if (!any_diverged) log << " no estimator diverged;";
  char final_errors[64];
  log << " final |ev|:";
  for (const RunSummary& s : result.runs) {
    std::snprintf(final_errors, sizeof final_errors, " %s %.3g", (s.backend + "_" + s.lrf_mode).c_str(),
                  s.final_error.v.norm());
    log << final_errors;
  }
  // CPU seconds of the run's thread by stage (core/cpu_clock.h); "other" is the rest of the
  // run: ground truth, error metrics and the result files.
  std::ostringstream cpu_header, cpu_row;
  const double render_s = stream.renderCpuSeconds();
  double accounted = source.cpuSeconds() + result.frontend_cpu_seconds;
  cpu_header << "render_s,sim_s,frontend_s";
  cpu_row << csv::formatDouble(render_s) << "," << csv::formatDouble(source.cpuSeconds() - render_s)
          << "," << csv::formatDouble(result.frontend_cpu_seconds);
  for (size_t i = 0; i < result.runs.size(); ++i) {
    cpu_header << "," << result.runs[i].backend << "_" << result.runs[i].lrf_mode << "_s";
    cpu_row << "," << csv::formatDouble(result.estimator_cpu_seconds[i]);
    accounted += result.estimator_cpu_seconds[i];
  }
  const double total_s = threadCpuSeconds() - cpu_start;
  cpu_header << ",other_s,total_s";
  cpu_row << "," << csv::formatDouble(total_s - accounted) << "," << csv::formatDouble(total_s);
  writeText((partial / kCpuFile).string(), cpu_header.str() + "\n" + cpu_row.str() + "\n");
  writeText((partial / "run.log").string(), log.str() + "\n");
  writeText((partial / "run.csv").string(), table.str());  // last: marks the run complete
  fs::rename(partial, runDir(dir, k));
  return log.str();
}

void checkOrWriteSpec(const MonteCarloSpec& spec, const std::string& dir) {
  const fs::path manifest = fs::path(dir) / "manifest.txt";
  if (fs::exists(manifest)) {
    const MonteCarloSpec old = MonteCarloSpec::read(dir);
    if (old.manifest() != spec.manifest())
      throw Error(manifest.string(), 0,
                  "holds another Monte Carlo (seed, runs, mode or estimators differ):\n" +
                      old.manifest() + "asked for:\n" + spec.manifest() +
                      "use another --out, or the same flags to resume");
    if (old.config_yaml != spec.config_yaml)
      throw Error((fs::path(dir) / "config.yaml").string(), 0,
                  "holds another config than the one given (file or --set differ); use another "
                  "--out, or the same config to resume");
    return;
  }
  if (fs::exists(dir) && !fs::is_empty(dir))
    throw Error(dir, 0, "exists and holds no sirvio_mc manifest.txt; refusing to write into it");
  fs::create_directories(fs::path(dir) / "runs");
  writeText((fs::path(dir) / "config.yaml").string(), spec.config_yaml);
  writeText(manifest.string(), spec.manifest());
}

}  // namespace

std::string MonteCarloSpec::manifest() const {
  std::ostringstream m;
  m << kManifestFirstLine << "\nseed: " << seed << "\nruns: " << runs << "\nmode: " << mode
    << "\nestimators: " << joined(estimators) << "\n";
  return m.str();
}

MonteCarloSpec MonteCarloSpec::read(const std::string& dir) {
  const std::string path = (fs::path(dir) / "manifest.txt").string();
  if (!fs::exists(path)) throw Error(path, 0, "missing: " + dir + " is no sirvio_mc output");
  std::istringstream in(readText(path));
  std::string line;
  std::map<std::string, std::string> fields;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1) {
      if (line != kManifestFirstLine) throw Error(path, 1, "not a sirvio_mc manifest");
      continue;
    }
    const size_t colon = line.find(": ");
    if (colon == std::string::npos) throw Error(path, n, "expected 'key: value'");
    fields[line.substr(0, colon)] = line.substr(colon + 2);
  }
  MonteCarloSpec spec;
  try {
    spec.seed = std::stoull(fields.at("seed"));
    spec.runs = std::stoull(fields.at("runs"));
    spec.mode = fields.at("mode");
    std::stringstream list(fields.at("estimators"));
    for (std::string item; std::getline(list, item, ',');) spec.estimators.push_back(item);
  } catch (const std::exception&) {
    throw Error(path, 0, "lacks seed, runs, mode or estimators, or holds a bad number");
  }
  spec.config_yaml = readText((fs::path(dir) / "config.yaml").string());
  return spec;
}

const std::vector<std::string>& allEstimatorNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& b : knownBackends())
      for (const auto& m : knownLrfModes()) out.push_back(b + "_" + m);
    return out;
  }();
  return names;
}

std::pair<std::string, std::string> splitEstimatorName(const std::string& name) {
  for (const auto& b : knownBackends())
    for (const auto& m : knownLrfModes())
      if (name == b + "_" + m) return {b, m};
  throw Error("unknown estimator '" + name + "' (known: " + joined(allEstimatorNames(), ", ") +
              ")");
}

uint64_t descentSeed(uint64_t seed, size_t k) { return sim::deriveSeed(seed, "mc_descent", k); }
uint64_t initSeed(uint64_t seed, size_t k) { return sim::deriveSeed(seed, "mc_init", k); }

std::pair<size_t, size_t> parseShard(const std::string& text) {
  const size_t slash = text.find('/');
  try {
    if (slash != std::string::npos && slash > 0 && slash + 1 < text.size() &&
        text.find_first_not_of("0123456789/") == std::string::npos) {
      const size_t i = std::stoull(text.substr(0, slash)), n = std::stoull(text.substr(slash + 1));
      if (n >= 1 && i < n) return {i, n};
    }
  } catch (const std::exception&) {
  }
  throw Error("--shard: expected i/n with 0 <= i < n (e.g. 0/4), got '" + text + "'");
}

std::string runDir(const std::string& dir, size_t k) {
  return (fs::path(dir) / "runs" / std::to_string(k)).string();
}

bool runComplete(const std::string& dir, size_t k) {
  const fs::path run = runDir(dir, k);
  if (!fs::exists(run)) return false;
  if (!fs::exists(run / "run.csv"))
    throw Error(run.string(), 0,
                "is a corrupt run (no run.csv; runs are renamed into place only when complete): "
                "inspect it and remove it to have it recomputed");
  return true;
}

MonteCarloResult runMonteCarlo(const MonteCarloSpec& spec, const MonteCarloOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (spec.runs == 0) throw Error("--runs must be at least 1");
  if (spec.estimators.empty()) throw Error("no estimator selected");
  for (const auto& e : spec.estimators) splitEstimatorName(e);
  if (options.shard_count == 0 || options.shard_index >= options.shard_count)
    throw Error("bad shard " + std::to_string(options.shard_index) + "/" +
                std::to_string(options.shard_count));
  if (options.threads < 1) throw Error("--threads must be at least 1");
  if (options.out_dir.empty()) throw Error("no output folder given (--out)");

  RunContext c{&spec, &options, ConfigFile::fromString(spec.config_yaml, "config"), {}, {}, {}, {}};
  c.config.read("sensors", c.sensors);
  c.sensors.validate("sensors");
  c.config.read("sim", c.sim);
  c.sim.mode = spec.mode;
  c.config.read("frontend", c.pipeline.frontend);
  c.pipeline.frontend.validate(c.config.file());
  c.config.read("eval", c.pipeline.eval);
  for (const auto& e : spec.estimators) {  // a bad ekf:/sliding: section fails here, not in a run
    const auto [backend, mode] = splitEstimatorName(e);
    makeEstimator(backend, mode, c.config, c.sensors);
  }

  checkOrWriteSpec(spec, options.out_dir);
  MonteCarloResult result;
  std::vector<size_t> todo;
  for (size_t k = options.shard_index; k < spec.runs; k += options.shard_count) {
    ++result.runs_in_shard;
    if (runComplete(options.out_dir, k)) ++result.runs_skipped;
    else todo.push_back(k);
  }
  if (todo.empty()) return result;
  c.terrain = sim::makeTerrain(c.sim.terrain);  // one terrain, shared read-only by all runs

  std::mutex lock;
  std::atomic<size_t> next{0};
  std::ofstream log((fs::path(options.out_dir) / "log.txt").string(), std::ios::app);
  const auto worker = [&] {
    for (size_t i; (i = next++) < todo.size();) {
      const size_t k = todo[i];
      std::string line;
      bool failed = false;
      try {
        line = runOne(c, k);
      } catch (const std::exception& e) {
        line = "run " + std::to_string(k) + " FAILED: " + e.what();
        failed = true;
        std::error_code ignored;
        fs::remove_all(fs::path(options.out_dir) / "runs" / (".partial-" + std::to_string(k)),
                       ignored);
      }
      std::lock_guard<std::mutex> guard(lock);
      (failed ? result.runs_failed : result.runs_done) += 1;
      log << line << "\n" << std::flush;
      if (failed) LOG(ERROR) << line;
      if (options.progress)
        options.progress(result.runs_done + result.runs_failed, todo.size(), line);
    }
  };
  // With runs in parallel the cores are full: OpenCV's own workers (the KLT's parallel_for_)
  // would only take turns with the runs, spin while they wait, and run outside the run
  // threads whose CPU time cpu_seconds.csv reports. Each call's result is the same in one
  // thread, so the runs' numbers do not change.
  const int run_threads = std::min<int>(options.threads, todo.size());
  const int opencv_threads = cv::getNumThreads();
  if (run_threads > 1) cv::setNumThreads(1);
  std::vector<std::thread> pool;
  for (int t = 1; t < run_threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (run_threads > 1) cv::setNumThreads(opencv_threads);
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void mergeMonteCarlo(const std::string& out_dir, const std::vector<std::string>& shard_dirs,
                     bool overwrite) {
  if (shard_dirs.empty()) throw Error("merge: no shard directory given");
  const MonteCarloSpec spec = MonteCarloSpec::read(shard_dirs.front());
  std::map<size_t, std::string> source_of;  // run k -> shard folder
  for (const auto& dir : shard_dirs) {
    const MonteCarloSpec other = MonteCarloSpec::read(dir);
    if (other.manifest() != spec.manifest() || other.config_yaml != spec.config_yaml)
      throw Error(dir, 0,
                  "was made with another config or seed than " + shard_dirs.front() +
                      " (manifest.txt or config.yaml differ): not a shard of the same Monte Carlo");
    for (size_t k = 0; k < spec.runs; ++k) {
      if (!runComplete(dir, k)) continue;
      const auto [it, fresh] = source_of.emplace(k, dir);
      if (!fresh)
        throw Error(dir, 0, "holds run " + std::to_string(k) + ", which " + it->second +
                                " holds too: shards must not overlap");
    }
  }
  std::vector<std::string> missing;
  for (size_t k = 0; k < spec.runs; ++k)
    if (!source_of.count(k)) missing.push_back(std::to_string(k));
  if (!missing.empty())
    throw Error("merge: runs " + joined(missing, " ") + " are in no shard (of " +
                std::to_string(spec.runs) + "); finish those shards first");
  if (fs::exists(out_dir)) {
    if (!overwrite) throw Error(out_dir, 0, "exists; pass --overwrite to replace it");
    for (const auto& dir : shard_dirs)
      if (fs::equivalent(dir, out_dir))
        throw Error(out_dir, 0, "is one of the shards; merge into a new folder");
    fs::remove_all(out_dir);
  }
  checkOrWriteSpec(spec, out_dir);
  std::ofstream log((fs::path(out_dir) / "log.txt").string());
  for (const auto& [k, dir] : source_of) {
    fs::copy(runDir(dir, k), runDir(out_dir, k), fs::copy_options::recursive);
    log << readText((fs::path(runDir(out_dir, k)) / "run.log").string());
  }
}

}  // namespace sirvio

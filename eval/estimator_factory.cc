#include "eval/estimator_factory.h"

#include <algorithm>

#include "backend_ekf/ekf_estimator.h"
#include "backend_sliding/sliding_window_estimator.h"
#include "core/error.h"

namespace sirvio {

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

const std::vector<std::string>& knownBackends() {
  static const std::vector<std::string> names = {"ekf", "sliding"};
  return names;
}

const std::vector<std::string>& knownLrfModes() {
  static const std::vector<std::string> names = {"none", "facet", "range_feature"};
  return names;
}

std::unique_ptr<Estimator> makeEstimator(const std::string& backend, const std::string& lrf_mode,
                                         const ConfigFile& config, const SensorOptions& sensors) {
  const auto& modes = knownLrfModes();
  if (std::find(modes.begin(), modes.end(), lrf_mode) == modes.end())
    throw Error("unknown LRF mode '" + lrf_mode + "' (known: " + joined(modes) + ")");
  if (backend == "ekf") {
    EkfOptions options;
    config.read("ekf", options);
    options.lrf_mode = lrf_mode;
    return std::make_unique<EkfEstimator>(options, sensors);
  }
  if (backend == "sliding") {
    SlidingOptions options;
    config.read("sliding", options);
    options.lrf_mode = lrf_mode;
    return std::make_unique<SlidingWindowEstimator>(options, sensors);
  }
  throw Error("unknown backend '" + backend + "' (known: " + joined(knownBackends()) + ")");
}

}  // namespace sirvio

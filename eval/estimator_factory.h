#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/estimator.h"
#include "core/sensor_options.h"

// Builds a back-end by name from the config's ekf: or sliding: section, with its lrf_mode
// set to the one asked for. Everything else in eval sees only core's Estimator.
namespace sirvio {

const std::vector<std::string>& knownBackends();  // ekf, sliding
const std::vector<std::string>& knownLrfModes();  // none, facet, range_feature

// Error for an unknown backend or mode, or a bad section of the config.
std::unique_ptr<Estimator> makeEstimator(const std::string& backend, const std::string& lrf_mode,
                                         const ConfigFile& config, const SensorOptions& sensors);

}  // namespace sirvio

#include "frontend/frontend_options.h"

#include <string>

#include "core/error.h"

namespace sirvio {

void FrontendOptions::validate(const std::string& source) const {
  if (selector.window % 2 != 1)
    throw Error(source, 0,
                "frontend.selector.window must be odd, got " + std::to_string(selector.window));
  if (drift_correction.patch_size % 2 != 1)
    throw Error(source, 0,
                "frontend.drift_correction.patch_size must be odd, got " +
                    std::to_string(drift_correction.patch_size));
  if (drift_correction.gauss_filter_size % 2 != 1)
    throw Error(source, 0,
                "frontend.drift_correction.gauss_filter_size must be odd, got " +
                    std::to_string(drift_correction.gauss_filter_size));
  if (grid_rows * grid_cols > max_features)
    throw Error(source, 0,
                "frontend: grid_rows * grid_cols must not exceed max_features (one corner per "
                "tile at least)");
}

}  // namespace sirvio

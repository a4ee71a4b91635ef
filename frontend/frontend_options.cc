#include "frontend/frontend_options.h"

#include <string>

#include "core/error.h"

namespace sirvio {

void FrontendOptions::validate(const std::string& source) const {
  if (selector.window % 2 != 1)
    throw Error(source, 0,
                "frontend.selector.window must be odd, got " + std::to_string(selector.window));
  if (grid_rows * grid_cols > max_features)
    throw Error(source, 0,
                "frontend: grid_rows * grid_cols must not exceed max_features (one corner per "
                "tile at least)");
}

}  // namespace sirvio

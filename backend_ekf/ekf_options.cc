#include "backend_ekf/ekf_options.h"

namespace sirvio {

std::string EkfOptions::effectiveDepthInit() const {
  if (depth_init != "default") return depth_init;
  return lrf_mode == "none" ? "pose_prior" : "lrf_plane";
}

}  // namespace sirvio

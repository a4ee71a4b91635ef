#include "backend_ekf/feature_bounds.h"

#include <cmath>

#include "factors/anchored_inverse_depth.h"

namespace sirvio {

std::vector<OutOfBoundsFeature> featuresOutOfBounds(const EkfState& state, int64_t camera_ns,
                                                    const Eigen::Isometry3d& T_IC, double min_rho,
                                                    double max_rho) {
  std::vector<OutOfBoundsFeature> out;
  const CloneBlock* camera = state.clone(camera_ns);
  for (const auto& [id, f] : state.features()) {
    const double rho = f.f.rho;
    if (!(rho >= min_rho) || !(rho <= max_rho)) {
      out.push_back({id, "rho " + std::to_string(rho) + " outside [min_rho, max_rho]"});
      continue;
    }
    const CloneBlock* anchor = state.clone(f.anchor_ns);
    if (!camera || !anchor) continue;
    const Eigen::Vector3d p_W = featureWorldPoint(f.f, anchor->T_WI, T_IC);
    const Eigen::Vector3d p_C = (camera->T_WI * T_IC).inverse() * p_W;
    if (!(p_C.z() > 0.0))
      out.push_back({id, "behind the camera (z " + std::to_string(p_C.z()) + " m)"});
  }
  return out;
}

}  // namespace sirvio

#include "backend_sliding/feature_depth.h"

#include <cmath>

namespace sirvio {

std::optional<double> inverseDepthToHorizontalPlane(const Eigen::Isometry3d& T_WC,
                                                    const Eigen::Vector2d& uv, double plane_z) {
  const Eigen::Vector3d ray_W = T_WC.linear() * Eigen::Vector3d(uv.x(), uv.y(), 1.0);
  const double dz = plane_z - T_WC.translation().z();
  const double rho = ray_W.z() / dz;
  if (!std::isfinite(rho) || rho <= 0.0) return std::nullopt;
  return rho;
}

}  // namespace sirvio

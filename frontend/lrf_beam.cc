#include "frontend/lrf_beam.h"

namespace sirvio {

LrfBeam::LrfBeam(const PinholeCamera& camera, const Eigen::Isometry3d& T_CL)
    : camera_(camera),
      origin_C_(T_CL.translation()),
      direction_C_(T_CL.linear().col(2).normalized()) {}

Eigen::Vector3d LrfBeam::pointInCamera(double range) const {
  return origin_C_ + range * direction_C_;
}

std::optional<Eigen::Vector2d> LrfBeam::pixel(const std::optional<double>& range) const {
  const Eigen::Vector3d p_C = range ? pointInCamera(*range) : direction_C_;
  Eigen::Vector2d uv;
  if (!camera_.project(p_C, &uv) || !camera_.isInImage(uv)) return std::nullopt;
  return uv;
}

}  // namespace sirvio

#include "core/lrf_beam.h"

namespace sirvio {

LrfBeam::LrfBeam(const Eigen::Isometry3d& T_CL)
    : origin_C_(T_CL.translation()), direction_C_(T_CL.linear().col(2).normalized()) {}

std::optional<Eigen::Vector2d> LrfBeam::pixel(const PinholeCamera& camera,
                                              const std::optional<double>& range) const {
  const Eigen::Vector3d p_C = range ? pointAt(*range) : direction_C_;
  Eigen::Vector2d uv;
  if (!camera.project(p_C, &uv) || !camera.isInImage(uv)) return std::nullopt;
  return uv;
}

}  // namespace sirvio

#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "core/pinhole_camera.h"

// Where the LRF beam meets the image: the beam starts at the LRF origin and runs along the
// LRF z axis (sensors.lrf.T_CL maps LRF coordinates into the camera frame). With a range r
// the lit terrain point p_C = p_CL + r · R_CL e_z projects to the "LRF pixel"; without one the
// beam's vanishing point (r → ∞) is used. When the LRF is aligned with the camera both are
// the principal point (the image centre for the paper's camera).
namespace sirvio {

class LrfBeam {
 public:
  LrfBeam(const PinholeCamera& camera, const Eigen::Isometry3d& T_CL);

  // The point at `range` metres along the beam, in the camera frame.
  Eigen::Vector3d pointInCamera(double range) const;
  // The LRF pixel (distorted, i.e. in the image); nullopt when the point lies behind the
  // camera or outside the image.
  std::optional<Eigen::Vector2d> pixel(const std::optional<double>& range) const;

 private:
  PinholeCamera camera_;
  Eigen::Vector3d origin_C_;
  Eigen::Vector3d direction_C_;
};

}  // namespace sirvio

#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "core/pinhole_camera.h"

// The LRF beam in camera coordinates, the one place it is derived from the mounting
// sensors.lrf.T_CL (LRF frame into camera frame; the beam is the LRF frame's z axis):
//   origin o = p_CL,   unit direction d = R_CL e_z,   the lit point p_C(r) = o + r·d.
// With a range r, p_C(r) projects to the "LRF pixel"; without one, the beam's vanishing
// point d (r → ∞). Identity T_CL is the optical axis, whose pixel is the principal point.
// The front-end scores the LRF pixel, the range models of factors/ predict r along d, and
// the back-ends initialise range features from it: all through this type.
namespace sirvio {

class LrfBeam {
 public:
  LrfBeam() = default;  // the optical axis
  explicit LrfBeam(const Eigen::Isometry3d& T_CL);

  const Eigen::Vector3d& origin_C() const { return origin_C_; }
  const Eigen::Vector3d& direction_C() const { return direction_C_; }

  // The point at `range` metres along the beam, in C.
  Eigen::Vector3d pointAt(double range) const { return origin_C_ + range * direction_C_; }

  // The LRF pixel (distorted, i.e. in the image) of the point at `range`, or of the
  // vanishing point without one; nullopt when that point lies behind the camera or outside
  // the image.
  std::optional<Eigen::Vector2d> pixel(const PinholeCamera& camera,
                                       const std::optional<double>& range) const;

 private:
  Eigen::Vector3d origin_C_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_C_ = Eigen::Vector3d::UnitZ();
};

}  // namespace sirvio

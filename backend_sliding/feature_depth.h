#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

// Initial inverse depth of a new SLAM feature, as the EKF does it (issue 9): the anchor
// camera ray b = [α, β, 1] meets a horizontal plane z_W = h, the ground at the pose prior's
// altitude (visual-only, "pose prior") or through the current LRF hit point ("LRF planar").
// With p_W = p_WC + R_WC b / ρ:  ρ = (R_WC b)_z / (h − p_WC,z).
namespace sirvio {

// Empty when the ray does not hit the plane in front of the camera.
std::optional<double> inverseDepthToHorizontalPlane(const Eigen::Isometry3d& T_WC,
                                                    const Eigen::Vector2d& uv, double plane_z);

}  // namespace sirvio

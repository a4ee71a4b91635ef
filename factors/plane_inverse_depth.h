#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "core/lrf_beam.h"

// The planar depth of a new feature (docs/ekf.md, "Feature initialization"; the smoother's
// depth prior, docs/sliding_window.md). A feature observed at normalized z in anchor camera a
// gets an inverse depth from a horizontal plane n = e_z of W, the ray's depth d = D/N along
// C_a's optical axis:
//   N = e_zᵀ R_WC b,  b = [α, β, 1],  R_WC = R_WIa R_IC,  ρ = N / D,
//   pose_prior: D = h − e_zᵀ p_WC   (ground plane z_W = h, p_WC = p_WIa + R_WIa p_IC)
//   lrf_plane:  D = e_zᵀ R_WC (o + r d_L)   (plane through the LRF hit point; o, d_L the beam)
// Jacobians (right perturbation of the anchor pose, ∂(e_zᵀ R v)/∂δθ = −e_zᵀ R [v]×):
//   ∂ρ = ∂N/D − ρ ∂D/D.
namespace sirvio {

struct PlaneDepth {
  bool valid = false;  // false when the ray misses the plane in front of the camera
  double rho = 0.0;
  Eigen::Matrix<double, 1, 6> J_pose = Eigen::Matrix<double, 1, 6>::Zero();  // [δp δθ] of T_WIa
  Eigen::RowVector2d J_z = Eigen::RowVector2d::Zero();                        // (α, β)
  double J_range = 0.0;                                                       // lrf_plane only
};

// e_zᵀ R_WIa R_IC v_C, the height in W of a vector given in C_a, and its Jacobian w.r.t. the
// right perturbation δθ of R_WIa: −e_zᵀ R_WIa [R_IC v_C]×. N is that of b, the lrf_plane D
// that of o + r d_L.
struct VerticalComponent {
  double value = 0.0;
  Eigen::RowVector3d J_theta = Eigen::RowVector3d::Zero();
};
VerticalComponent verticalComponentInW(const Eigen::Matrix3d& R_WIa, const Eigen::Matrix3d& R_IC,
                                       const Eigen::Vector3d& v_C);

// pose_prior when range is empty (plane height h), lrf_plane otherwise.
PlaneDepth planeInverseDepth(const Eigen::Isometry3d& T_WIa, const Eigen::Isometry3d& T_IC,
                             const Eigen::Vector2d& z, double h,
                             const std::optional<double>& range, const LrfBeam& beam);

}  // namespace sirvio

#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "factors/pose_block.h"  // isometryFromPoseBlock

// Anchored inverse-depth features (Civera, Davison, Montiel, "Inverse Depth Parametrization
// for Monocular SLAM", T-RO 2008; the paper's eq. EKF_SLAMupdate1) and the small geometric
// helpers every visual model of factors/ shares.
//
// A feature is (α, β, ρ): normalized image coordinates in its anchor camera C_a and the
// inverse depth along C_a's z axis (docs/architecture.md, "Conventions"):
//     p_W = p_WCa + R_WCa · [α, β, 1]ᵀ / ρ,      T_WCa = T_WIa · T_IC.
// Pose perturbations are those of the pose block (factors/pose_manifold.h): p ⊞ δp = p + δp,
// R ⊞ δθ = R·Exp(δθ), tangent order [δp δθ]. The same convention perturbs T_IC.
namespace sirvio {

using Matrix36 = Eigen::Matrix<double, 3, 6>;

struct InverseDepthFeature {
  double alpha = 0.0;
  double beta = 0.0;
  double rho = 0.0;

  InverseDepthFeature() = default;
  InverseDepthFeature(double a, double b, double r) : alpha(a), beta(b), rho(r) {}
  explicit InverseDepthFeature(const Eigen::Vector3d& v) : alpha(v[0]), beta(v[1]), rho(v[2]) {}
  // Reads the 3-double parameter block [α, β, ρ].
  explicit InverseDepthFeature(const double* block)
      : alpha(block[0]), beta(block[1]), rho(block[2]) {}

  Eigen::Vector3d vector() const { return {alpha, beta, rho}; }
  // [α, β, 1]: the anchor-camera ray through the feature, scaled to unit z.
  Eigen::Vector3d bearing() const { return {alpha, beta, 1.0}; }
  // The point in C_a, bearing / ρ. Requires ρ ≠ 0.
  Eigen::Vector3d pointInAnchor() const;

  // The feature of a point given in its anchor camera frame. Requires p_Ca.z() > 0.
  static InverseDepthFeature fromPointInAnchor(const Eigen::Vector3d& p_Ca);
};

// T_WC = T_WI · T_IC.
Eigen::Isometry3d cameraPose(const Eigen::Isometry3d& T_WI, const Eigen::Isometry3d& T_IC);

// The feature's world point p_W. Requires ρ ≠ 0. Optional Jacobians (right perturbations):
//   J_anchor    ∂p_W/∂[δp_WIa δθ_WIa]   = [I, −R_WIa [p_Ia]×]
//   J_feature   ∂p_W/∂[α β ρ]           = [R_WCa e_x/ρ, R_WCa e_y/ρ, −R_WCa b/ρ²]
//   J_extrinsic ∂p_W/∂[δp_IC δθ_IC]     = [R_WIa, −R_WCa [b/ρ]×]
// with p_Ia = p_IC + R_IC b/ρ the point in the anchor IMU frame and b = [α, β, 1].
Eigen::Vector3d featureWorldPoint(const InverseDepthFeature& f, const Eigen::Isometry3d& T_WIa,
                                  const Eigen::Isometry3d& T_IC, Matrix36* J_anchor = nullptr,
                                  Eigen::Matrix3d* J_feature = nullptr,
                                  Matrix36* J_extrinsic = nullptr);

// The feature anchored in T_WIa·T_IC of a world point. Requires the point in front of C_a.
InverseDepthFeature featureFromWorldPoint(const Eigen::Vector3d& p_W,
                                          const Eigen::Isometry3d& T_WIa,
                                          const Eigen::Isometry3d& T_IC);


}  // namespace sirvio

#pragma once

#include <ceres/manifold.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "factors/pose_block.h"

// The pose parameter block shared by every Ceres cost function in sirvio:
// 7 doubles [p_x p_y p_z q_x q_y q_z q_w] (Eigen's quaternion coeff order; layout and
// readers in factors/pose_block.h), with the RIGHT perturbation of docs/architecture.md
// ("Conventions"):  p ⊞ δp = p + δp,  q ⊞ δθ = q ⊗ Exp(δθ),  tangent [δp δθ].
//
// Ceres' EigenQuaternionManifold perturbs on the left (Exp(δ) ⊗ q) with a different angle
// scale, so it does not match the Jacobians of factors/, which are all written in this
// right-perturbation tangent space.
//
// A cost function that computes its Jacobian J_t (m×6) in this tangent space hands Ceres the
// ambient Jacobian J_t · poseMinusJacobian(x) (m×7). Because
// MinusJacobian(x) · PlusJacobian(x) = I₆, Ceres' product J_ambient · PlusJacobian(x) is J_t
// exactly, and ceres::GradientChecker agrees.
namespace sirvio {

class PoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kPoseAmbientSize; }
  int TangentSize() const override { return kPoseTangentSize; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  // Row-major 7×6.
  bool PlusJacobian(const double* x, double* jacobian) const override;
  // y ⊟ x = [p_y − p_x, Log(q_x⁻¹ ⊗ q_y)], so that (x ⊞ δ) ⊟ x = δ.
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  // Row-major 6×7: ∂(y ⊟ x)/∂y at y = x.
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

// ∂(x ⊞ δ)/∂δ at δ = 0 (7×6).
Eigen::Matrix<double, 7, 6> posePlusJacobian(const double* x);
// ∂(y ⊟ x)/∂y at y = x (6×7); the left inverse of posePlusJacobian(x).
Eigen::Matrix<double, 6, 7> poseMinusJacobian(const double* x);

// x ⊞ δ and y ⊟ x on Eigen vectors, for tests and the marginalization prior.
Eigen::Matrix<double, 7, 1> posePlus(const Eigen::Matrix<double, 7, 1>& x,
                                     const Eigen::Matrix<double, 6, 1>& delta);
Eigen::Matrix<double, 6, 1> poseMinus(const Eigen::Matrix<double, 7, 1>& y,
                                      const Eigen::Matrix<double, 7, 1>& x);

}  // namespace sirvio

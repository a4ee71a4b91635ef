#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

// SO(3) helpers with the conventions of docs/architecture.md: Hamilton quaternions, right
// perturbations R = R̂ · Exp(δθ). Formulas from Forster et al., "On-Manifold
// Preintegration for Real-Time Visual-Inertial Odometry", T-RO 2017, eqs. (3)-(8).
namespace sirvio::so3 {

// [v]×: skew(a) * b == a.cross(b).
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

// Inverse of skew for a skew-symmetric matrix.
Eigen::Vector3d vee(const Eigen::Matrix3d& S);

// Exponential map (Rodrigues), exact to machine precision for tiny angles.
Eigen::Matrix3d Exp(const Eigen::Vector3d& phi);
Eigen::Quaterniond ExpQuaternion(const Eigen::Vector3d& phi);

// Logarithm with angle in [0, π]; stable near 0 and near π.
Eigen::Vector3d Log(const Eigen::Matrix3d& R);
Eigen::Vector3d Log(const Eigen::Quaterniond& q);

// Right Jacobian Jr(φ): Exp(φ + δφ) ≈ Exp(φ) Exp(Jr(φ) δφ)   (Forster eq. 8).
Eigen::Matrix3d rightJacobian(const Eigen::Vector3d& phi);
// Jr⁻¹(φ): Log(Exp(φ) Exp(δφ)) ≈ φ + Jr⁻¹(φ) δφ   (Forster eq. 9).
Eigen::Matrix3d rightJacobianInverse(const Eigen::Vector3d& phi);
// Left Jacobian Jl(φ) = Jr(-φ).
Eigen::Matrix3d leftJacobian(const Eigen::Vector3d& phi);

// Conversions; the quaternion is normalized and returned with w >= 0.
Eigen::Quaterniond toQuaternion(const Eigen::Matrix3d& R);
Eigen::Matrix3d toRotation(const Eigen::Quaterniond& q);

// Right-perturbation plus and minus: plus(R, δ) = R·Exp(δ), minus(R1, R0) = Log(R0ᵀ R1).
Eigen::Quaterniond plus(const Eigen::Quaterniond& q, const Eigen::Vector3d& delta);
Eigen::Vector3d minus(const Eigen::Quaterniond& q1, const Eigen::Quaterniond& q0);

// Projects a nearly orthonormal matrix onto SO(3) (SVD), to remove accumulated round-off.
Eigen::Matrix3d normalizeRotation(const Eigen::Matrix3d& R);

}  // namespace sirvio::so3

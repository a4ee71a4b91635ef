#include "factors/pose_manifold.h"

#include "core/so3.h"

namespace sirvio {

namespace {
using Mat76R = Eigen::Matrix<double, 7, 6, Eigen::RowMajor>;
using Mat67R = Eigen::Matrix<double, 6, 7, Eigen::RowMajor>;
}  // namespace

bool PoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Eigen::Vector3d p = posePosition(x) + Eigen::Vector3d(delta[0], delta[1], delta[2]);
  const Eigen::Quaterniond q =
      (poseQuaternion(x) * so3::ExpQuaternion(Eigen::Vector3d(delta[3], delta[4], delta[5])))
          .normalized();
  setPose(p, q, x_plus_delta);
  return true;
}

bool PoseManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Mat76R> J(jacobian);
  J = posePlusJacobian(x);
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Eigen::Vector3d dp = posePosition(y) - posePosition(x);
  const Eigen::Vector3d dtheta = so3::Log(poseQuaternion(x).conjugate() * poseQuaternion(y));
  Eigen::Map<Eigen::Matrix<double, 6, 1>> out(y_minus_x);
  out << dp, dtheta;
  return true;
}

bool PoseManifold::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Mat67R> J(jacobian);
  J = poseMinusJacobian(x);
  return true;
}

// q ⊗ Exp(δθ) ≈ q ⊗ [δθ/2, 1]: the vector part is (w I + [q_v]×) δθ/2, the scalar −q_vᵀ δθ/2.
// The Jacobian is taken at the stored (unnormalized) coefficients scaled to unit norm, which
// is what Plus differentiates to first order for a unit quaternion.
Eigen::Matrix<double, 7, 6> posePlusJacobian(const double* x) {
  const Eigen::Quaterniond q = poseQuaternion(x);
  Eigen::Matrix<double, 7, 6> J = Eigen::Matrix<double, 7, 6>::Zero();
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 3>(3, 3) = 0.5 * (q.w() * Eigen::Matrix3d::Identity() + so3::skew(q.vec()));
  J.block<1, 3>(6, 3) = -0.5 * q.vec().transpose();
  return J;
}

// Log(q_x⁻¹ ⊗ q_y) ≈ 2·vec(q_x⁻¹ ⊗ q_y) near y = x, and vec(q̄ ⊗ q_y) is
// (w I − [q_v]×) q_y,v − q_v q_y,w. Then MinusJacobian·PlusJacobian =
// w² I − [q_v]ײ + q_v q_vᵀ = (w² + |q_v|²) I = I.
Eigen::Matrix<double, 6, 7> poseMinusJacobian(const double* x) {
  const Eigen::Quaterniond q = poseQuaternion(x);
  Eigen::Matrix<double, 6, 7> J = Eigen::Matrix<double, 6, 7>::Zero();
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 3>(3, 3) = 2.0 * (q.w() * Eigen::Matrix3d::Identity() - so3::skew(q.vec()));
  J.block<3, 1>(3, 6) = -2.0 * q.vec();
  return J;
}

Eigen::Matrix<double, 7, 1> posePlus(const Eigen::Matrix<double, 7, 1>& x,
                                     const Eigen::Matrix<double, 6, 1>& delta) {
  Eigen::Matrix<double, 7, 1> out;
  PoseManifold().Plus(x.data(), delta.data(), out.data());
  return out;
}

Eigen::Matrix<double, 6, 1> poseMinus(const Eigen::Matrix<double, 7, 1>& y,
                                      const Eigen::Matrix<double, 7, 1>& x) {
  Eigen::Matrix<double, 6, 1> out;
  PoseManifold().Minus(y.data(), x.data(), out.data());
  return out;
}

}  // namespace sirvio

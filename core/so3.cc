#include "core/so3.h"

#include <Eigen/SVD>
#include <cmath>

namespace sirvio::so3 {
namespace {
// Below this angle the series expansions are used; their truncation error is O(θ⁴) relative,
// far below double precision at this threshold.
constexpr double kSmallAngle = 1e-5;
}  // namespace

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(),
       v.z(), 0.0, -v.x(),
       -v.y(), v.x(), 0.0;
  return S;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& S) {
  return Eigen::Vector3d(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1)) * 0.5;
}

Eigen::Matrix3d Exp(const Eigen::Vector3d& phi) {
  const double theta2 = phi.squaredNorm();
  const double theta = std::sqrt(theta2);
  const Eigen::Matrix3d K = skew(phi);
  double a, b;  // R = I + a K + b K²
  if (theta < kSmallAngle) {
    a = 1.0 - theta2 / 6.0;
    b = 0.5 - theta2 / 24.0;
  } else {
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
  }
  return Eigen::Matrix3d::Identity() + a * K + b * K * K;
}

Eigen::Quaterniond ExpQuaternion(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const double half = 0.5 * theta;
  // sin(θ/2)/θ, with its series near zero.
  const double k = theta < kSmallAngle ? 0.5 - theta * theta / 48.0 : std::sin(half) / theta;
  Eigen::Quaterniond q(std::cos(half), k * phi.x(), k * phi.y(), k * phi.z());
  return q.normalized();
}

Eigen::Vector3d Log(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the same rotation with angle in [0, π]
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  // θ = 2 atan2(|v|, w) is well conditioned everywhere, unlike acos((tr R - 1)/2).
  const double theta = 2.0 * std::atan2(s, q.w());
  if (s < 1e-12) return 2.0 * v / q.w();  // θ/s → 2/w as s → 0
  return (theta / s) * v;
}

Eigen::Vector3d Log(const Eigen::Matrix3d& R) { return Log(toQuaternion(R)); }

Eigen::Matrix3d rightJacobian(const Eigen::Vector3d& phi) {
  const double theta2 = phi.squaredNorm();
  const double theta = std::sqrt(theta2);
  const Eigen::Matrix3d K = skew(phi);
  double a, b;  // Jr = I - a K + b K²
  if (theta < kSmallAngle) {
    a = 0.5 - theta2 / 24.0;
    b = 1.0 / 6.0 - theta2 / 120.0;
  } else {
    a = (1.0 - std::cos(theta)) / theta2;
    b = (theta - std::sin(theta)) / (theta2 * theta);
  }
  return Eigen::Matrix3d::Identity() - a * K + b * K * K;
}

Eigen::Matrix3d rightJacobianInverse(const Eigen::Vector3d& phi) {
  const double theta2 = phi.squaredNorm();
  const double theta = std::sqrt(theta2);
  const Eigen::Matrix3d K = skew(phi);
  double b;  // Jr⁻¹ = I + ½ K + b K²
  if (theta < kSmallAngle) {
    b = 1.0 / 12.0 + theta2 / 720.0;
  } else {
    b = 1.0 / theta2 - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  }
  return Eigen::Matrix3d::Identity() + 0.5 * K + b * K * K;
}

Eigen::Matrix3d leftJacobian(const Eigen::Vector3d& phi) { return rightJacobian(-phi); }

Eigen::Quaterniond toQuaternion(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

Eigen::Matrix3d toRotation(const Eigen::Quaterniond& q) { return q.normalized().toRotationMatrix(); }

Eigen::Quaterniond plus(const Eigen::Quaterniond& q, const Eigen::Vector3d& delta) {
  return (q * ExpQuaternion(delta)).normalized();
}

Eigen::Vector3d minus(const Eigen::Quaterniond& q1, const Eigen::Quaterniond& q0) {
  return Log(q0.conjugate() * q1);
}

Eigen::Matrix3d normalizeRotation(const Eigen::Matrix3d& R) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d out = svd.matrixU() * svd.matrixV().transpose();
  if (out.determinant() < 0.0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1.0;
    out = U * svd.matrixV().transpose();
  }
  return out;
}

}  // namespace sirvio::so3

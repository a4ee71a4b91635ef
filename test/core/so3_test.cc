#include "core/so3.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test/support/jacobian_check.h"

namespace sirvio {
namespace {

// Tolerances: rotations, quaternions and their products here are O(1), so 1e-15 to 1e-14 is
// a few ulps (2.2e-16) of one operation and 1e-13 to 1e-12 a short chain of them; Log loses
// digits near π (as ε / sin θ) and Jr⁻¹ grows there, hence 1e-10 for Log and Jr·Jr⁻¹.

Eigen::Vector3d randomAxisAngle(std::mt19937& rng, double max_angle) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, max_angle);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized() * u(rng);
}

TEST(So3, ExpLogRoundTripAcrossAngles) {
  std::mt19937 rng(1);
  for (double max_angle : {1e-9, 1e-6, 1e-3, 1.0, 3.0, M_PI - 1e-6}) {
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d phi = randomAxisAngle(rng, max_angle);
      const Eigen::Matrix3d R = so3::Exp(phi);
      EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-14);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
      EXPECT_LT((so3::Exp(so3::Log(R)) - R).norm(), 1e-12) << "angle " << phi.norm();
      if (phi.norm() < M_PI - 1e-3) {
        EXPECT_LT((so3::Log(R) - phi).norm(), 1e-10 * std::max(1.0, phi.norm()));
      }
    }
  }
}

TEST(So3, ExpMatchesEigenAngleAxis) {
  const Eigen::Vector3d phi(0.3, -0.7, 1.1);
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix();
  EXPECT_LT((so3::Exp(phi) - expected).norm(), 1e-14);
  EXPECT_LT((so3::ExpQuaternion(phi).toRotationMatrix() - expected).norm(), 1e-14);
}

TEST(So3, LogNearPiKeepsTheAxis) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
  for (double eps : {0.0, 1e-12, 1e-8, 1e-4}) {
    const Eigen::Vector3d phi = axis * (M_PI - eps);
    const Eigen::Vector3d back = so3::Log(so3::Exp(phi));
    EXPECT_NEAR(back.norm(), M_PI - eps, 1e-7);
    EXPECT_NEAR(std::abs(back.normalized().dot(axis)), 1.0, 1e-7);
  }
}

TEST(So3, SkewIsTheCrossProduct) {
  const Eigen::Vector3d a(1.0, -2.0, 0.5), b(0.3, 0.2, -4.0);
  EXPECT_LT((so3::skew(a) * b - a.cross(b)).norm(), 1e-15);
  EXPECT_LT((so3::vee(so3::skew(a)) - a).norm(), 1e-15);
}

// Exp(φ + δ) = Exp(φ) Exp(Jr(φ) δ) to first order: Log(Exp(φ)ᵀ Exp(φ + δ)) has Jacobian Jr(φ).
TEST(So3, RightJacobianMatchesNumericDifferentiation) {
  std::mt19937 rng(2);
  for (double max_angle : {1e-8, 1e-3, 0.5, 2.0, 3.0}) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d phi = randomAxisAngle(rng, max_angle);
      const Eigen::Matrix3d R = so3::Exp(phi);
      auto f = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
        return so3::Log(Eigen::Matrix3d(R.transpose() * so3::Exp(phi + d)));
      };
      expectJacobianNear(so3::rightJacobian(phi), f, 3, 1e-8);
      // Log(Exp(φ) Exp(δ)) has Jacobian Jr⁻¹(φ).
      auto g = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
        return so3::Log(Eigen::Matrix3d(R * so3::Exp(d)));
      };
      expectJacobianNear(so3::rightJacobianInverse(phi), g, 3, 1e-8);
      EXPECT_LT((so3::rightJacobian(phi) * so3::rightJacobianInverse(phi) -
                 Eigen::Matrix3d::Identity()).norm(), 1e-10);
    }
  }
}

TEST(So3, QuaternionRotationConversionsAgree) {
  std::mt19937 rng(3);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d phi = randomAxisAngle(rng, M_PI);
    const Eigen::Matrix3d R = so3::Exp(phi);
    const Eigen::Quaterniond q = so3::toQuaternion(R);
    EXPECT_GE(q.w(), 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_LT((so3::toRotation(q) - R).norm(), 1e-13);
    const Eigen::Vector3d delta(0.01, -0.02, 0.03);
    EXPECT_LT((so3::minus(so3::plus(q, delta), q) - delta).norm(), 1e-12);
  }
}

TEST(So3, NormalizeRotationRemovesDrift) {
  Eigen::Matrix3d R = so3::Exp(Eigen::Vector3d(0.4, 0.1, -0.2));
  R(0, 1) += 1e-6;
  const Eigen::Matrix3d fixed = so3::normalizeRotation(R);
  EXPECT_LT((fixed.transpose() * fixed - Eigen::Matrix3d::Identity()).norm(), 1e-14);
  EXPECT_LT((fixed - R).norm(), 2e-6);
}

}  // namespace
}  // namespace sirvio

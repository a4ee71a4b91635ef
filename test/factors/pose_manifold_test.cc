#include "factors/pose_manifold.h"

#include <ceres/manifold_test_utils.h>
#include <gtest/gtest.h>

#include <random>
#include <unordered_set>

#include "core/so3.h"
#include "factors/parameter_ids.h"
#include "test/support/jacobian_check.h"

namespace sirvio {
namespace {

using Pose = Eigen::Matrix<double, 7, 1>;
using Tangent = Eigen::Matrix<double, 6, 1>;

// A random unit pose; `angle` bounds the rotation angle (tiny values probe the series).
Pose randomPose(std::mt19937_64& rng, double angle = 3.0, double position = 100.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Vector3d axis(u(rng), u(rng), u(rng));
  axis.normalize();
  const double theta = angle * 0.5 * (1.0 + u(rng));
  Pose x;
  setPose(position * Eigen::Vector3d(u(rng), u(rng), 10.0 * u(rng)),
          so3::ExpQuaternion(theta * axis), x.data());
  return x;
}

Tangent randomTangent(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Tangent d;
  for (int k = 0; k < 6; ++k) d[k] = u(rng);
  return d;
}

TEST(PoseManifold, PlusIsRightPerturbation) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose x = randomPose(rng);
    const Tangent d = randomTangent(rng, 0.5);
    const Pose y = posePlus(x, d);
    EXPECT_TRUE(posePosition(y.data()).isApprox(posePosition(x.data()) + d.head<3>(), 1e-14));
    const Eigen::Matrix3d R_expected =
        poseQuaternion(x.data()).toRotationMatrix() * so3::Exp(d.tail<3>());
    EXPECT_TRUE(poseQuaternion(y.data()).toRotationMatrix().isApprox(R_expected, 1e-13));
    EXPECT_NEAR(poseQuaternion(y.data()).norm(), 1.0, 1e-15);
  }
}

TEST(PoseManifold, MinusInvertsPlus) {
  std::mt19937_64 rng(2);
  for (double scale : {1.0, 1e-3, 1e-9}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Pose x = randomPose(rng);
      const Tangent d = randomTangent(rng, scale);
      const Tangent back = poseMinus(posePlus(x, d), x);
      EXPECT_LE((back - d).norm(), 1e-12 * std::max(1.0, 1000.0 * scale)) << back.transpose();
    }
  }
}

// Minus does not depend on the sign of either quaternion: q and −q are one rotation.
TEST(PoseManifold, MinusIgnoresQuaternionSign) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose x = randomPose(rng);
    const Pose y = posePlus(x, randomTangent(rng, 1.0));
    Pose y_flipped = y;
    y_flipped.tail<4>() *= -1.0;
    EXPECT_LE((poseMinus(y_flipped, x) - poseMinus(y, x)).norm(), 1e-12);
  }
}

TEST(PoseManifold, JacobiansMatchCentralDifferences) {
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 24; ++trial) {
    const Pose x = randomPose(rng, trial % 3 == 0 ? 1e-7 : 3.0);
    const Eigen::Matrix<double, 7, 6> Jp = posePlusJacobian(x.data());
    expectJacobianNear(Jp, [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return posePlus(x, d);
    }, 6, 1e-6);
    // MinusJacobian differentiates y ↦ y ⊟ x in the ambient coordinates of y at y = x.
    const Eigen::Matrix<double, 6, 7> Jm = poseMinusJacobian(x.data());
    expectJacobianNear(Jm, [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return poseMinus(x + d, x);
    }, 7, 1e-6, 1e-5);
    EXPECT_TRUE((Jm * Jp).isApprox(Eigen::Matrix<double, 6, 6>::Identity(), 1e-14));
  }
}

// Ceres' own manifold invariants (Hertzberg et al. 2013), as ceres' manifold_test.cc runs them.
TEST(PoseManifold, CeresManifoldInvariantsHold) {
  using namespace ceres;  // the invariant macro names its matchers unqualified
  std::mt19937_64 rng(5);
  const PoseManifold manifold;
  for (int trial = 0; trial < 24; ++trial) {
    // Positions of order 1: Ceres' relative check of a 1e-6 delta cannot absorb the round-off
    // of adding it to a kilometre-sized coordinate.
    const Pose x_fixed = randomPose(rng, trial % 4 == 0 ? 1e-8 : 3.0, 1.0);
    const Vector x = x_fixed;
    const Vector delta = randomTangent(rng, trial % 2 == 0 ? 1.0 : 1e-6);
    // y within angle π of x, so that Plus(x, Minus(y, x)) returns y with its own sign.
    const Vector y = posePlus(x_fixed, randomTangent(rng, 1.5));
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, 1e-9);
  }
}

TEST(ParameterIds, CompareAndHashByValue) {
  EXPECT_EQ(PoseId{3}, PoseId{3});
  EXPECT_NE(PoseId{3}, PoseId{4});
  EXPECT_LT(FeatureId{1}, FeatureId{2});
  std::unordered_set<SpeedBiasId> ids{{1}, {2}, {1}};
  EXPECT_EQ(ids.size(), 2u);
}

}  // namespace
}  // namespace sirvio

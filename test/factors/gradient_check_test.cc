#include "test/support/gradient_check.h"

#include <ceres/sized_cost_function.h>
#include <gtest/gtest.h>

#include "factors/pose_block.h"

namespace sirvio {
namespace {

// r = [x₀², x₀ x₁] with the Jacobian scaled by `jacobian_gain` (1: correct) and an optional
// extra residual offset when Jacobians are asked for (a cost whose residual depends on it).
class Quadratic final : public ceres::SizedCostFunction<2, 2> {
 public:
  Quadratic(double jacobian_gain, double offset_with_jacobians)
      : gain_(jacobian_gain), offset_(offset_with_jacobians) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const double* x = p[0];
    r[0] = x[0] * x[0] + (J ? offset_ : 0.0);
    r[1] = x[0] * x[1];
    if (J && J[0]) {
      J[0][0] = gain_ * 2.0 * x[0];
      J[0][1] = 0.0;
      J[0][2] = gain_ * x[1];
      J[0][3] = gain_ * x[0];
    }
    return true;
  }

 private:
  double gain_, offset_;
};

// r = p (the pose block's position): its tangent Jacobian is [R, 0] under PoseManifold.
class PosePosition final : public ceres::SizedCostFunction<3, 7> {
 public:
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    for (int i = 0; i < 3; ++i) r[i] = p[0][i];
    if (J && J[0]) {
      for (int k = 0; k < 21; ++k) J[0][k] = 0.0;
      for (int i = 0; i < 3; ++i) J[0][i * 7 + i] = 1.0;  // ∂p/∂p in ambient coordinates
    }
    return true;
  }
};

TEST(GradientCheck, PassesACorrectJacobianAndFailsAWrongOne) {
  const double x[2] = {1.5, -0.7};
  test::GradientCheckOptions strict;
  strict.strict = true;
  EXPECT_TRUE(test::passesGradientChecker(Quadratic(1.0, 0.0), {x}, {nullptr}, strict));
  // 0.1 % wrong is far above the 1e-6 tolerance, in the block-scaled and the strict check.
  EXPECT_FALSE(test::passesGradientChecker(Quadratic(1.001, 0.0), {x}, {nullptr}));
  EXPECT_FALSE(test::passesGradientChecker(Quadratic(1.001, 0.0), {x}, {nullptr}, strict));
}

TEST(GradientCheck, FailsWhenTheResidualDependsOnAskingForJacobians) {
  const double x[2] = {1.5, -0.7};
  EXPECT_FALSE(test::passesGradientChecker(Quadratic(1.0, 1e-3), {x}, {nullptr}));
}

TEST(GradientCheck, DifferentiatesThroughThePoseManifold) {
  double pose[7];
  setPose(Eigen::Vector3d(1, 2, 3),
          Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, -1).normalized())), pose);
  test::GradientCheckOptions strict;
  strict.strict = true;
  EXPECT_TRUE(
      test::passesGradientChecker(PosePosition(), {pose}, test::poseManifolds({true}), strict));
  EXPECT_FALSE(test::passesGradientChecker(PosePosition(), {pose}, {nullptr, nullptr}))
      << "a block count mismatch is a failure, not a pass";
}

}  // namespace
}  // namespace sirvio

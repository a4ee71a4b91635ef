#include "factors/first_estimate_cost.h"

#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include <random>

#include "core/error.h"

namespace sirvio {
namespace {

// A nonlinear two-block residual: r = [a₀ b₀ b₁ − 1, sin(a₁) + b₁²].
struct TwoBlocks {
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    r[0] = a[0] * b[0] * b[1] - T(1.0);
    r[1] = sin(a[1]) + b[1] * b[1];
    return true;
  }
};

std::shared_ptr<ceres::CostFunction> inner() {
  return std::make_shared<ceres::AutoDiffCostFunction<TwoBlocks, 2, 2, 2>>(new TwoBlocks);
}

struct Evaluated {
  Eigen::Vector2d r;
  Eigen::Matrix<double, 2, 2, Eigen::RowMajor> J_a, J_b;
};

Evaluated evaluate(const ceres::CostFunction& cost, const Eigen::Vector2d& a,
                   const Eigen::Vector2d& b) {
  Evaluated e;
  const double* params[] = {a.data(), b.data()};
  double* jacobians[] = {e.J_a.data(), e.J_b.data()};
  EXPECT_TRUE(cost.Evaluate(params, e.r.data(), jacobians));
  return e;
}

// The residual is the inner one at the current values; the Jacobian is the inner one with the
// linearized block at its linearization point and the other at its current value.
TEST(FirstEstimateCost, ResidualNowJacobianAtTheFirstEstimate) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const auto plain = inner();
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector2d a(u(rng), u(rng)), b(u(rng), u(rng)), b_lin(u(rng), u(rng));
    const FirstEstimateCost fej(plain, {std::nullopt, Eigen::VectorXd(b_lin)});
    const Evaluated now = evaluate(*plain, a, b), at_lin = evaluate(*plain, a, b_lin);
    const Evaluated got = evaluate(fej, a, b);
    EXPECT_EQ(got.r, now.r);
    EXPECT_EQ(got.J_a, at_lin.J_a);
    EXPECT_EQ(got.J_b, at_lin.J_b);
    // Not the current Jacobian (b and b_lin differ, and so does the derivative in b₁).
    EXPECT_GT((got.J_b - now.J_b).norm(), 1e-6);
  }
}

TEST(FirstEstimateCost, WithoutLinearizationPointsItIsTheInnerCost) {
  const auto plain = inner();
  const FirstEstimateCost same(plain, {std::nullopt, std::nullopt});
  const Eigen::Vector2d a(0.3, -1.2), b(0.7, 1.9);
  const Evaluated want = evaluate(*plain, a, b), got = evaluate(same, a, b);
  EXPECT_EQ(got.r, want.r);
  EXPECT_EQ(got.J_a, want.J_a);
  EXPECT_EQ(got.J_b, want.J_b);
  EXPECT_EQ(same.num_residuals(), 2);
  EXPECT_EQ(same.parameter_block_sizes(), plain->parameter_block_sizes());
}

TEST(FirstEstimateCost, RejectsLinearizationPointsThatDoNotFit) {
  EXPECT_THROW(FirstEstimateCost(inner(), {std::nullopt}), Error);
  EXPECT_THROW(FirstEstimateCost(inner(), {std::nullopt, Eigen::VectorXd::Zero(3)}), Error);
  EXPECT_THROW(FirstEstimateCost(nullptr, {}), Error);
}

}  // namespace
}  // namespace sirvio

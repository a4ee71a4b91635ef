#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <functional>
#include <sstream>
#include <string>

// The one numeric-differentiation check that every Jacobian test in sirvio uses.
//
// `f` maps a perturbation δ (size `input_dim`, applied by the caller as x ⊞ δ: plain
// addition for vectors, R·Exp(δ) for rotations) to the function value; the analytic
// Jacobian is ∂f/∂δ at δ = 0. The numeric Jacobian uses the fourth-order central stencil
// (f(-2h) - 8 f(-h) + 8 f(h) - f(2h)) / 12h, whose truncation error O(h⁴) sits far below the
// tolerance for smooth models.
namespace sirvio::test {

using VectorFunction = std::function<Eigen::VectorXd(const Eigen::VectorXd& delta)>;

inline Eigen::MatrixXd numericJacobian(const VectorFunction& f, int input_dim,
                                       double step = 1e-4) {
  const Eigen::VectorXd f0 = f(Eigen::VectorXd::Zero(input_dim));
  Eigen::MatrixXd J(f0.size(), input_dim);
  for (int k = 0; k < input_dim; ++k) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(input_dim);
    auto at = [&](double s) {
      d[k] = s * step;
      return f(d);
    };
    J.col(k) = (at(-2) - 8.0 * at(-1) + 8.0 * at(1) - at(2)) / (12.0 * step);
  }
  return J;
}

// Passes when every entry satisfies |J_analytic - J_numeric| <= rel_tol · max(1, |J|_max),
// with |J|_max the largest absolute entry of the numeric Jacobian: a relative tolerance for
// large Jacobians, an absolute one for tiny ones.
inline ::testing::AssertionResult jacobianNear(const Eigen::MatrixXd& analytic,
                                               const VectorFunction& f, int input_dim,
                                               double rel_tol = 1e-6, double step = 1e-4) {
  const Eigen::MatrixXd numeric = numericJacobian(f, input_dim, step);
  if (analytic.rows() != numeric.rows() || analytic.cols() != numeric.cols()) {
    return ::testing::AssertionFailure()
           << "Jacobian size " << analytic.rows() << "x" << analytic.cols()
           << " but the function has " << numeric.rows() << " outputs and " << input_dim
           << " inputs";
  }
  const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
  const Eigen::MatrixXd diff = analytic - numeric;
  Eigen::Index r = 0, c = 0;
  const double worst = diff.cwiseAbs().maxCoeff(&r, &c);
  if (worst <= rel_tol * scale) return ::testing::AssertionSuccess();
  std::ostringstream s;
  s << "Jacobian mismatch: worst entry (" << r << ", " << c << ") analytic " << analytic(r, c)
    << " numeric " << numeric(r, c) << ", |diff| " << worst << " > " << rel_tol * scale
    << "\nanalytic:\n" << analytic << "\nnumeric:\n" << numeric;
  return ::testing::AssertionFailure() << s.str();
}

}  // namespace sirvio::test

// EXPECT_TRUE wrapper, so a failure points at the test's line.
#define expectJacobianNear(analytic, f, input_dim, ...) \
  EXPECT_TRUE(::sirvio::test::jacobianNear((analytic), (f), (input_dim), ##__VA_ARGS__))

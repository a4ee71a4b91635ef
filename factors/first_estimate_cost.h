#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

// First-estimate Jacobians inside the window (Huang, Mourikis and Roumeliotis 2008 for the
// EKF; Basalt's linearized states for the smoother): a factor's residual at the current
// values, its Jacobian with some parameter blocks held at their linearization points. A block
// in the marginalization prior is linearized there at x_lin; when the window's own factors
// are linearized at the current value instead, the two disagree on the unobservable
// directions (scale under constant velocity, yaw) and together observe them.
namespace sirvio {

class FirstEstimateCost : public ceres::CostFunction {
 public:
  // x_lin[k]: the ambient value block k's Jacobian is taken at, or nothing for the current.
  FirstEstimateCost(std::shared_ptr<ceres::CostFunction> inner,
                    std::vector<std::optional<Eigen::VectorXd>> x_lin);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::shared_ptr<ceres::CostFunction> inner_;
  std::vector<std::optional<Eigen::VectorXd>> x_lin_;
};

}  // namespace sirvio

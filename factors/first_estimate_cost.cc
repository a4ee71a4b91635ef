#include "factors/first_estimate_cost.h"

#include "core/error.h"

namespace sirvio {

FirstEstimateCost::FirstEstimateCost(std::shared_ptr<ceres::CostFunction> inner,
                                     std::vector<std::optional<Eigen::VectorXd>> x_lin)
    : inner_(std::move(inner)), x_lin_(std::move(x_lin)) {
  if (!inner_) throw Error("first-estimate cost: no cost function");
  const std::vector<int32_t>& sizes = inner_->parameter_block_sizes();
  if (x_lin_.size() != sizes.size())
    throw Error("first-estimate cost: one linearization point per parameter block");
  for (size_t k = 0; k < sizes.size(); ++k)
    if (x_lin_[k] && x_lin_[k]->size() != sizes[k])
      throw Error("first-estimate cost: a linearization point of the wrong size");
  *mutable_parameter_block_sizes() = sizes;
  set_num_residuals(inner_->num_residuals());
}

bool FirstEstimateCost::Evaluate(double const* const* parameters, double* residuals,
                                 double** jacobians) const {
  if (!inner_->Evaluate(parameters, residuals, nullptr)) return false;
  if (!jacobians) return true;
  std::vector<const double*> at_lin(x_lin_.size());
  for (size_t k = 0; k < x_lin_.size(); ++k)
    at_lin[k] = x_lin_[k] ? x_lin_[k]->data() : parameters[k];
  Eigen::VectorXd unused(num_residuals());
  return inner_->Evaluate(at_lin.data(), unused.data(), jacobians);
}

}  // namespace sirvio

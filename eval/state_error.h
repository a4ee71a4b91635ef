#pragma once

#include <Eigen/Core>

#include "core/types.h"

// The error of one estimate against the truth at its time (docs/eval.md): true minus
// estimate in W for position and velocity; for attitude the rotation vector δθ of the right
// perturbation R_true = R̂ · Exp(δθ), i.e. δθ = Log(R̂ᵀ R_true), the convention of the
// estimators' covariance (core/types.h). NEES of each 3-block: eᵀ P⁻¹ e with P the matching
// diagonal block of the estimate's own covariance.
namespace sirvio {

struct StateError {
  double t = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      // m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();      // m/s
  Eigen::Vector3d theta = Eigen::Vector3d::Zero();  // rad
  double nees_p = 0.0, nees_v = 0.0, nees_theta = 0.0;
  Eigen::Vector3d sigma_p = Eigen::Vector3d::Zero();  // the estimate's own 1σ per axis
  Eigen::Vector3d sigma_v = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_theta = Eigen::Vector3d::Zero();

  // True when every error and NEES is a finite number.
  bool finite() const;
};

StateError stateError(const NavState& truth, const StateEstimate& estimate);

// eᵀ P⁻¹ e; NaN when P is not finite or not positive definite.
double nees(const Eigen::Vector3d& e, const Eigen::Matrix3d& P);

}  // namespace sirvio

#pragma once

#include <ceres/problem.h>

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "backend_sliding/window_state.h"
#include "core/types.h"

// Covariance of the window's newest state, [δp δv δθ δb_g δb_a] in the right-perturbation
// convention of core/types.h, for NEES like the EKF's (docs/sliding_window.md).
//
// It is the inverse of the Schur complement of the window's information JᵀJ (prior included)
// onto the newest state's 15 tangent coordinates. JᵀJ squares the condition number of J (at
// 12 km, position known to kilometres, relative poses to millimetres, range-feature inverse
// depths to 1e-8 /m), so it is never formed: a QR of the column-scaled Jacobian with the
// newest state's columns last, J D = Q R, gives
//     Σ_newest = D_n R_nn⁻¹ R_nn⁻ᵀ D_n,
// with R_nn the trailing 15×15 block of R and D_n its column scales.
namespace sirvio {

// The square-root information of the window (prior included) at its current values, over
// every block in the order below (features, the older states, the newest state last):
// J D = Q R with D the unit-norm column scales, so that Σ = D R⁻¹ R⁻ᵀ D.
struct WindowSquareRoot {
  bool ok = false;
  std::string failure;  // why not, when !ok
  Eigen::MatrixXd R;    // n × n, upper triangular
  Eigen::VectorXd d;    // column scales
  std::map<const double*, int> column;  // tangent offset of each parameter block

  // j Σ jᵀ for a row j over the window's tangent coordinates (n entries): ‖R⁻ᵀ D jᵀ‖².
  double marginalVariance(const Eigen::RowVectorXd& j) const;
};

// Over the residual blocks `residuals` of `problem` (all of them when empty).
WindowSquareRoot windowSquareRoot(ceres::Problem& problem, WindowState& window,
                                  const std::vector<ceres::ResidualBlockId>& residuals = {});

struct NewestCovariance {
  bool ok = false;
  std::string failure;  // why not, when !ok (a divergence reason)
  Matrix15 covariance = Matrix15::Zero();
};

// `problem` must be built on `window`'s blocks (WindowFactorBuilder::problem).
NewestCovariance newestStateCovariance(ceres::Problem& problem, WindowState& window);

}  // namespace sirvio

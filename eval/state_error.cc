#include "eval/state_error.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

#include "core/so3.h"

namespace sirvio {

bool StateError::finite() const {
  return p.allFinite() && v.allFinite() && theta.allFinite() && std::isfinite(nees_p) &&
         std::isfinite(nees_v) && std::isfinite(nees_theta);
}

double nees(const Eigen::Vector3d& e, const Eigen::Matrix3d& P) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (!e.allFinite() || !P.allFinite()) return kNaN;
  const Eigen::LLT<Eigen::Matrix3d> llt(0.5 * (P + P.transpose()));
  if (llt.info() != Eigen::Success) return kNaN;
  return e.dot(llt.solve(e));
}

StateError stateError(const NavState& truth, const StateEstimate& estimate) {
  namespace ei = error_index;
  const NavState& x = estimate.state;
  const Matrix15& P = estimate.covariance;
  StateError out;
  out.t = x.t;
  out.p = truth.p_WI - x.p_WI;
  out.v = truth.v_WI - x.v_WI;
  out.theta = so3::minus(truth.q_WI.normalized(), x.q_WI.normalized());
  out.nees_p = nees(out.p, P.block<3, 3>(ei::kPosition, ei::kPosition));
  out.nees_v = nees(out.v, P.block<3, 3>(ei::kVelocity, ei::kVelocity));
  out.nees_theta = nees(out.theta, P.block<3, 3>(ei::kRotation, ei::kRotation));
  out.sigma_p = P.diagonal().segment<3>(ei::kPosition).cwiseSqrt();
  out.sigma_v = P.diagonal().segment<3>(ei::kVelocity).cwiseSqrt();
  out.sigma_theta = P.diagonal().segment<3>(ei::kRotation).cwiseSqrt();
  return out;
}

}  // namespace sirvio

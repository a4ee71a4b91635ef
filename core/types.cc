#include "core/types.h"

#include <Eigen/Cholesky>

#include "core/error.h"
#include "core/so3.h"

namespace sirvio {

FrameTracks matureTracks(const FrameTracks& frame, int min_track_length) {
  FrameTracks out;
  out.t = frame.t;
  out.range = frame.range;
  for (const auto& o : frame.obs)
    if (o.track_length >= min_track_length) out.obs.push_back(o);
  return out;
}

NavState boxplus(const NavState& x, const Vector15& delta) {
  namespace ei = error_index;
  NavState y = x;
  y.p_WI += delta.segment<3>(ei::kPosition);
  y.v_WI += delta.segment<3>(ei::kVelocity);
  y.q_WI = so3::plus(x.q_WI, delta.segment<3>(ei::kRotation));
  y.b_g += delta.segment<3>(ei::kGyroBias);
  y.b_a += delta.segment<3>(ei::kAccelBias);
  return y;
}

Vector15 boxminus(const NavState& a, const NavState& b) {
  namespace ei = error_index;
  Vector15 d;
  d.segment<3>(ei::kPosition) = a.p_WI - b.p_WI;
  d.segment<3>(ei::kVelocity) = a.v_WI - b.v_WI;
  d.segment<3>(ei::kRotation) = so3::minus(a.q_WI, b.q_WI);
  d.segment<3>(ei::kGyroBias) = a.b_g - b.b_g;
  d.segment<3>(ei::kAccelBias) = a.b_a - b.b_a;
  return d;
}

void InitialState::validate(const std::string& source) const {
  const bool finite = std::isfinite(state.t) && state.p_WI.allFinite() &&
                      state.v_WI.allFinite() && state.q_WI.coeffs().allFinite() &&
                      state.b_g.allFinite() && state.b_a.allFinite();
  if (!finite) throw Error(source, 0, "initial state is not finite");
  if (std::abs(state.q_WI.norm() - 1.0) > 1e-6)
    throw Error(source, 0, "initial orientation is not a unit quaternion");
  if (!covariance.allFinite()) throw Error(source, 0, "initial covariance is not finite");
  // Symmetric to rounding of the caller's own arithmetic, relative to its largest entry.
  const double scale = covariance.cwiseAbs().maxCoeff();
  if ((covariance - covariance.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale)
    throw Error(source, 0, "initial covariance is not symmetric");
  if (Eigen::LLT<Matrix15>(covariance).info() != Eigen::Success)
    throw Error(source, 0, "initial covariance is not positive definite");
}

}  // namespace sirvio

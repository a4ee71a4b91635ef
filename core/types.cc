#include "core/types.h"

#include <Eigen/Cholesky>

#include "core/error.h"

namespace sirvio {

FrameTracks matureTracks(const FrameTracks& frame, int min_track_length) {
  FrameTracks out;
  out.t = frame.t;
  out.range = frame.range;
  for (const auto& o : frame.obs)
    if (o.track_length >= min_track_length) out.obs.push_back(o);
  return out;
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

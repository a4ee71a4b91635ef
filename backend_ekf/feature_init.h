#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "backend_ekf/ekf_state.h"
#include "core/lrf_beam.h"
#include "factors/plane_inverse_depth.h"

// SLAM feature initialization (docs/ekf.md, "Feature initialization"). A feature observed at
// normalized z in the newest clone a gets (α, β) = z and the inverse depth of a horizontal
// plane (factors/plane_inverse_depth.h: the pose-prior ground plane, or the plane through
// the LRF hit point). The planar assumption's own uncertainty follows Civera et al. 2008:
// σ_ρ = ratio·ρ. For pose_prior the state Jacobian keeps only the attitude: the plane is
// placed by the prior, so the filter must not learn p_z from it (the paper's visual-only
// scale stays unobserved).
namespace sirvio {

// What the initialization needs from the measurements.
struct DepthPrior {
  enum class Kind { kPosePrior, kLrfPlane, kConstant } kind = Kind::kPosePrior;
  double ground_height_W = 0.0;
  double range = 0.0;  // kLrfPlane: the current LRF reading
  double sigma_range = 1.0;
  double rho0 = 0.0, sigma_rho = 0.0;  // kConstant
  double depth_sigma_ratio = 0.5;
};

// Augments the state with the feature of observation z anchored at clone anchor_ns, with
// J_x from the plane Jacobians and Q = J_z σ_z² J_zᵀ + J_r σ_r² J_rᵀ + diag(0, 0, σ_ρ²).
// False (state unchanged) when the plane gives no positive depth.
bool initializePlanarFeature(EkfState* state, uint64_t track_id, const Eigen::Vector2d& z,
                             int64_t anchor_ns, const Eigen::Isometry3d& T_IC,
                             const LrfBeam& beam, double sigma_z, const DepthPrior& prior);

// The paper's range feature: anchored at the clone of its creation frame with the mean and
// covariance of initRangeFeature (factors/range_feature_factor.h). It depends on the range
// and the beam alone, so J_x = 0 and Q is that covariance. False when the clone is gone or
// the range gives no valid feature.
bool initializeRangeFeature(EkfState* state, uint64_t track_id, double range, int64_t anchor_ns,
                            const LrfBeam& beam, double sigma_range, double sigma_z);

}  // namespace sirvio

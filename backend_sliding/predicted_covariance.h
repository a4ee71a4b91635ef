#pragma once

#include "core/types.h"
#include "factors/imu_preintegration.h"

// The covariance of a state predicted by an IMU preintegration from a state whose marginal
// covariance is known: what the smoother reports for an image it does not solve
// (sliding.solve_images other than every, docs/sliding_window.md, "Keyframe-only solves").
//
// With the deltas corrected to the biases of state i (ImuPreintegration::predict), right
// perturbations R = R̂ Exp(δθ) and additive p, v, b:
//   δp_j = δp_i + Δt δv_i − R_i [Δp]× δθ_i + R_i (∂Δp/∂b_g δb_g + ∂Δp/∂b_a δb_a) + R_i η_p
//   δv_j = δv_i − R_i [Δv]× δθ_i + R_i (∂Δv/∂b_g δb_g + ∂Δv/∂b_a δb_a) + R_i η_v
//   δθ_j = ΔRᵀ δθ_i + ∂ΔR/∂b_g δb_g + η_θ
//   δb_j = δb_i + random walk,
// with [η_θ η_v η_p] the preintegration's noise (Forster et al. T-RO 2017: bias
// correction eq. 44, noise propagation eqs. 62-63),
// so that P_j = Φ P_i Φᵀ + G Σ_η Gᵀ. In the linearized problem this is exactly the marginal
// covariance of a newest state tied to its predecessor by the IMU factor alone.
namespace sirvio {

// Φ = ∂δx_j / ∂δx_i, in the order [δp δv δθ δb_g δb_a] of core/types.h.
Matrix15 predictionTransition(const NavState& state_i, const ImuPreintegration& pre);

// Φ P_i Φᵀ plus the preintegration noise and the bias random walks over its Δt.
Matrix15 predictedCovariance(const Matrix15& P_i, const NavState& state_i,
                             const ImuPreintegration& pre);

}  // namespace sirvio

#pragma once

#include <Eigen/Core>

#include "core/sensor_options.h"
#include "core/types.h"

// IMU propagation over one interval Δt with the sample held constant (docs/ekf.md,
// "Propagation"). With ω = ω_m − b_g, a = a_m − b_a and g the world gravity:
//   R⁺ = R·Exp(ω Δt),  v⁺ = v + (R a + g) Δt,  p⁺ = p + v Δt + ½ (R a + g) Δt²,
// biases constant. Φ is the exact Jacobian of this discrete map in the error state
// [δp δv δθ δb_g δb_a] (right perturbation):
//   ∂p⁺/∂δv = I Δt,  ∂p⁺/∂δθ = −½ R[a]× Δt²,  ∂p⁺/∂δb_a = −½ R Δt²,
//   ∂v⁺/∂δθ = −R[a]× Δt,  ∂v⁺/∂δb_a = −R Δt,
//   ∂θ⁺/∂δθ = Exp(ω Δt)ᵀ,  ∂θ⁺/∂δb_g = −J_r(ω Δt) Δt,
// and Q_d integrates the white noises of sensors.imu (densities σ, per √Hz) over Δt:
//   Q_pp = σ_a² Δt³/3, Q_pv = σ_a² Δt²/2, Q_vv = σ_a² Δt, Q_θθ = σ_g² Δt,
//   Q_bg = σ_bg² Δt, Q_ba = σ_ba² Δt (isotropic, so R drops out).
namespace sirvio {

struct ImuStep {
  NavState state;
  Matrix15 Phi;
  Matrix15 Qd;
};

ImuStep propagateImu(const NavState& x, const ImuSample& sample, double dt,
                     const Eigen::Vector3d& gravity_W, const ImuOptions& noise);

}  // namespace sirvio

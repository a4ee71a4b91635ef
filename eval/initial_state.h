#pragma once

#include <cstdint>

#include "core/types.h"
#include "eval/eval_options.h"

// The prior sirvio_run gives every estimator (docs/eval.md, "Initial state").
namespace sirvio {

// The truth itself, with eval.init's truth_* sigmas (small, but explicit).
InitialState truthPrior(const NavState& truth, const InitOptions& options);

// The paper's perturbation (Sec. V), drawn from `seed`:
//   v̂ = init.velocity ([0, 0, −56] m/s) whatever the truth, covariance diag(velocity_sigma²);
//   R_true = R̂ · Exp(δθ), δθ ~ N(0, σ² I) with σ = attitude_3sigma_deg / 3, covariance σ² I;
//   p̂_i = p_i − s_i · position_fraction · |p_i| with random signs s_i = ±1, covariance
//   diag((position_fraction · |p_i|)²) (at least 1 m² per axis), so the error is 20 % of
//   the true position on every axis and its NEES is exactly 3;
//   biases at the truth's with init's bias sigmas.
InitialState perturbedPrior(const NavState& truth, const InitOptions& options, uint64_t seed);

}  // namespace sirvio

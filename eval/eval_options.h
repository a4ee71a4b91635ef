#pragma once

#include <Eigen/Core>

#include "core/config.h"

// The "eval:" section of a config file: the divergence rule, the NEES band, the initial
// state sirvio_run gives the estimators, and progress reporting (docs/eval.md).
namespace sirvio {

// The initial state: the ground truth's first state ("truth"), or the paper's perturbation
// ("perturbed", Sec. V: velocity fixed at [0, 0, -56] m/s, 1 deg 3σ attitude error per axis,
// 20 % error on the true initial position), each with a covariance that matches it.
struct InitOptions {
  // perturbed
  Eigen::Vector3d velocity{0.0, 0.0, -56.0};      // m/s, the estimate, whatever the truth
  Eigen::Vector3d velocity_sigma{15.0, 15.0, 1.0};  // m/s: 45 m/s 3σ horizontal wind (Sec. V)
  double attitude_3sigma_deg = 1.0;               // per axis
  double position_fraction = 0.2;                 // |δp_i| = fraction · |p_i| of the truth
  // truth: the covariance of a prior that is (nearly) exact
  double truth_position_sigma = 1.0;     // m
  double truth_velocity_sigma = 0.1;     // m/s
  double truth_attitude_sigma_deg = 0.1;
  // both: the biases start at the truth's (zero when the dataset has none) with these sigmas
  double gyro_bias_sigma = 1e-3;   // rad/s
  double accel_bias_sigma = 1e-2;  // m/s²

  template <class V>
  void visit(V& v) {
    v.field("velocity", velocity, "m/s, perturbed initial velocity estimate");
    v.field("velocity_sigma", velocity_sigma, "m/s, its 1-sigma per axis", Check::positive());
    v.field("attitude_3sigma_deg", attitude_3sigma_deg, "deg, 3-sigma attitude error per axis",
            Check::nonNegative());
    v.field("position_fraction", position_fraction,
            "perturbed position error per axis, as a fraction of the true position",
            Check::nonNegative());
    v.field("truth_position_sigma", truth_position_sigma, "m, --init truth", Check::positive());
    v.field("truth_velocity_sigma", truth_velocity_sigma, "m/s, --init truth", Check::positive());
    v.field("truth_attitude_sigma_deg", truth_attitude_sigma_deg, "deg, --init truth",
            Check::positive());
    v.field("gyro_bias_sigma", gyro_bias_sigma, "rad/s, initial gyro bias sigma",
            Check::positive());
    v.field("accel_bias_sigma", accel_bias_sigma, "m/s^2, initial accel bias sigma",
            Check::positive());
  }
};

struct EvalOptions {
  // Divergence (the paper gives no number): a run has diverged when the back-end says so, a
  // state or error is NaN, or the velocity error norm at the end exceeds this.
  double divergence_final_velocity_error = 5.0;  // m/s
  double band_probability = 0.95;                // two-sided NEES band
  int progress_every = 100;                      // frames between plain progress lines
  InitOptions init;

  template <class V>
  void visit(V& v) {
    v.field("divergence_final_velocity_error", divergence_final_velocity_error,
            "m/s; a final velocity error norm above it is divergence", Check::positive());
    v.field("band_probability", band_probability, "probability of the two-sided NEES band",
            Check{0.0, 1.0, true, true, {}});
    v.field("progress_every", progress_every, "frames between progress lines off a terminal",
            Check::atLeast(1));
    v.section("init", init);
  }
};

}  // namespace sirvio

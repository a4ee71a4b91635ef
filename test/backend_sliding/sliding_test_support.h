#pragma once

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <random>

#include "backend_sliding/sliding_window_estimator.h"
#include "core/so3.h"
#include "sim/simulation.h"

// Shared pieces of the smoother's tests: a short feature-level flight, a prior drawn around
// the truth, and the loop that feeds a SimulationStream to an estimator.
namespace sirvio::test {

// Options for tests: the solver's time budget out of the way, so that results depend on
// iterations only, never on the machine's load.
inline SlidingOptions testOptions() {
  SlidingOptions o;
  o.max_solver_time = 1e3;
  return o;
}

// Level flight over flat ground at z = 0, in features mode, low enough for parallax.
inline sim::SimOptions lowFlight(double duration, double altitude = 400.0,
                                 const Eigen::Vector3d& velocity = {20.0, 6.0, -2.0}) {
  sim::SimOptions o;
  o.mode = "features";
  o.duration = duration;
  o.terrain.type = "flat";
  o.terrain.flat_height_m = 0.0;
  o.trajectory.type = "horizontal";
  o.trajectory.start_altitude = altitude;
  o.trajectory.start_xy = Eigen::Vector2d(-200.0, 100.0);
  o.trajectory.velocity = velocity;
  o.trajectory.duration = duration + 1.0;
  o.features.num_features = 60;
  return o;
}

inline sim::SimOptions noiseFree(sim::SimOptions o) {
  o.noise.imu = false;
  o.noise.lrf = false;
  o.noise.pixels = false;
  return o;
}

// 1σ of the prior: position, velocity, attitude, gyro bias, accel bias.
struct PriorSigmas {
  double p = 5.0, v = 0.5, theta = 0.01, b_g = 1e-3, b_a = 1e-2;
  Matrix15 covariance() const {
    Eigen::Matrix<double, 15, 1> d;
    d << Eigen::Vector3d::Constant(p * p), Eigen::Vector3d::Constant(v * v),
        Eigen::Vector3d::Constant(theta * theta), Eigen::Vector3d::Constant(b_g * b_g),
        Eigen::Vector3d::Constant(b_a * b_a);
    return d.asDiagonal();
  }
};

// The truth perturbed by an error drawn from the prior covariance (so that NEES is χ²).
inline NavState perturbed(const NavState& truth, const Matrix15& P, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix<double, 15, 1> z;
  for (int k = 0; k < 15; ++k) z[k] = n(rng);
  const Eigen::Matrix<double, 15, 1> e = Eigen::LLT<Matrix15>(P).matrixL() * z;
  return boxplus(truth, e);
}

// [δp δv δθ δb_g δb_a] of the estimate relative to the truth (right perturbation).
inline Eigen::Matrix<double, 15, 1> stateError(const NavState& est, const NavState& truth) {
  return boxminus(est, truth);
}

// Feeds the stream to the estimator, initialized at the first IMU sample from `make_prior`
// (given the truth there); calls on_frame after every frame with the truth at its time.
// `filter` may edit the tracks before they are given.
struct RunHooks {
  std::function<NavState(const NavState& truth)> make_prior;
  Matrix15 prior_covariance;
  std::function<void(const StateEstimate&, const NavState& truth, const FrameTracks&)> on_frame;
  std::function<void(FrameTracks*)> filter;
};

// Hooks that start the estimator at the truth perturbed by a draw from `rng` of the default
// prior covariance (PriorSigmas), with that covariance as the prior's.
inline RunHooks perturbedPriorHooks(std::mt19937_64& rng) {
  RunHooks hooks;
  hooks.prior_covariance = PriorSigmas{}.covariance();
  const Matrix15 P = hooks.prior_covariance;
  hooks.make_prior = [P, &rng](const NavState& truth) { return perturbed(truth, P, rng); };
  return hooks;
}

inline void run(sim::SimulationStream& stream, Estimator& estimator, const RunHooks& hooks) {
  sim::SimEvent e;
  bool initialized = false;
  NavState truth;
  while (stream.next(&e)) {
    if (e.kind == sim::SimEvent::Kind::kImu) {
      truth = e.truth;
      if (!initialized) {
        estimator.initialize(InitialState(hooks.make_prior(truth), hooks.prior_covariance));
        initialized = true;
      }
      estimator.addImu(e.imu);
    } else if (e.kind == sim::SimEvent::Kind::kTracks) {
      FrameTracks tracks = e.tracks;
      if (hooks.filter) hooks.filter(&tracks);
      estimator.addFrame(tracks);
      if (hooks.on_frame) hooks.on_frame(estimator.estimate(), truth, tracks);
      if (estimator.status().diverged()) return;
    }
  }
}

}  // namespace sirvio::test

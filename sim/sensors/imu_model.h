#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "core/sensor_options.h"
#include "core/types.h"
#include "sim/sensors/simulation_seeds.h"

// A discrete IMU from continuous-time densities (docs/architecture.md, "Defaults": MPU-9250):
// white noise of density σ has standard deviation σ/√Δt per sample, a bias random walk of
// density σ_b steps by σ_b·√Δt per sample (Crassidis 2006; Kalibr's IMU noise model).
namespace sirvio::sim {

class ImuModel {
 public:
  // `seed` seeds the four noise sources (gyro and accel white noise and bias walks), each
  // with its own generator. With noise off, measurements are exact and biases stay put.
  ImuModel(const ImuOptions& options, const Eigen::Vector3d& gravity_W, uint64_t seed,
           bool noise = true, const Eigen::Vector3d& b_g0 = Eigen::Vector3d::Zero(),
           const Eigen::Vector3d& b_a0 = Eigen::Vector3d::Zero());

  // The next sample, at time t (samples come 1/rate_hz apart): the biases first take one
  // random-walk step (not before the first sample), then
  //   gyro  = ω_I + b_g + n_g,   accel = R_WIᵀ (a_W − g_W) + b_a + n_a.
  ImuSample measure(double t, const Eigen::Quaterniond& q_WI, const Eigen::Vector3d& a_W,
                    const Eigen::Vector3d& omega_I);

  // Biases of the latest sample (the ground truth written beside it).
  const Eigen::Vector3d& gyroBias() const { return b_g_; }
  const Eigen::Vector3d& accelBias() const { return b_a_; }
  double dt() const { return dt_; }

  // Per-sample standard deviations of the white noise and of the bias steps.
  double gyroNoiseSigma() const { return gyro_sigma_; }
  double accelNoiseSigma() const { return accel_sigma_; }
  double gyroWalkSigma() const { return gyro_walk_sigma_; }
  double accelWalkSigma() const { return accel_walk_sigma_; }

 private:
  static Eigen::Vector3d draw(GaussianSource& source, double sigma);

  Eigen::Vector3d gravity_W_;
  bool noise_;
  double dt_;
  double gyro_sigma_, accel_sigma_, gyro_walk_sigma_, accel_walk_sigma_;
  GaussianSource gyro_noise_, accel_noise_, gyro_walk_, accel_walk_;
  Eigen::Vector3d b_g_, b_a_;
  bool first_ = true;
};

}  // namespace sirvio::sim

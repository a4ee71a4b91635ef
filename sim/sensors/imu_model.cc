#include "sim/sensors/imu_model.h"

#include <cmath>

namespace sirvio::sim {

ImuModel::ImuModel(const ImuOptions& options, const Eigen::Vector3d& gravity_W, uint64_t seed,
                   bool noise, const Eigen::Vector3d& b_g0, const Eigen::Vector3d& b_a0)
    : gravity_W_(gravity_W),
      noise_(noise),
      dt_(1.0 / options.rate_hz),
      gyro_sigma_(options.gyro_noise_density / std::sqrt(dt_)),
      accel_sigma_(options.accel_noise_density / std::sqrt(dt_)),
      gyro_walk_sigma_(options.gyro_random_walk * std::sqrt(dt_)),
      accel_walk_sigma_(options.accel_random_walk * std::sqrt(dt_)),
      gyro_noise_(deriveSeed(seed, "imu.gyro_noise")),
      accel_noise_(deriveSeed(seed, "imu.accel_noise")),
      gyro_walk_(deriveSeed(seed, "imu.gyro_walk")),
      accel_walk_(deriveSeed(seed, "imu.accel_walk")),
      b_g_(b_g0),
      b_a_(b_a0) {}

Eigen::Vector3d ImuModel::draw(GaussianSource& source, double sigma) {
  Eigen::Vector3d n;
  for (int i = 0; i < 3; ++i) n[i] = sigma * source();
  return n;
}

ImuSample ImuModel::measure(double t, const Eigen::Quaterniond& q_WI, const Eigen::Vector3d& a_W,
                            const Eigen::Vector3d& omega_I) {
  if (noise_ && !first_) {
    b_g_ += draw(gyro_walk_, gyro_walk_sigma_);
    b_a_ += draw(accel_walk_, accel_walk_sigma_);
  }
  first_ = false;
  ImuSample s;
  s.t = t;
  s.gyro = omega_I + b_g_;
  s.accel = q_WI.conjugate() * (a_W - gravity_W_) + b_a_;
  if (noise_) {
    s.gyro += draw(gyro_noise_, gyro_sigma_);
    s.accel += draw(accel_noise_, accel_sigma_);
  }
  return s;
}

}  // namespace sirvio::sim

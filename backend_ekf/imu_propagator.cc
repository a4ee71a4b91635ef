#include "backend_ekf/imu_propagator.h"

#include "core/so3.h"

namespace sirvio {

namespace ei = error_index;

ImuStep propagateImu(const NavState& x, const ImuSample& sample, double dt,
                     const Eigen::Vector3d& gravity_W, const ImuOptions& noise) {
  const Eigen::Vector3d omega = sample.gyro - x.b_g;
  const Eigen::Vector3d a = sample.accel - x.b_a;
  const Eigen::Matrix3d R = x.q_WI.toRotationMatrix();
  const Eigen::Vector3d acc_W = R * a + gravity_W;
  const Eigen::Vector3d phi = omega * dt;

  ImuStep step;
  step.state = x;
  step.state.t = x.t + dt;
  step.state.p_WI = x.p_WI + x.v_WI * dt + 0.5 * acc_W * dt * dt;
  step.state.v_WI = x.v_WI + acc_W * dt;
  step.state.q_WI = so3::plus(x.q_WI, phi);

  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d Ra_x = R * so3::skew(a);
  Matrix15& F = step.Phi;
  F.setIdentity();
  F.block<3, 3>(ei::kPosition, ei::kVelocity) = I * dt;
  F.block<3, 3>(ei::kPosition, ei::kRotation) = -0.5 * Ra_x * dt * dt;
  F.block<3, 3>(ei::kPosition, ei::kAccelBias) = -0.5 * R * dt * dt;
  F.block<3, 3>(ei::kVelocity, ei::kRotation) = -Ra_x * dt;
  F.block<3, 3>(ei::kVelocity, ei::kAccelBias) = -R * dt;
  F.block<3, 3>(ei::kRotation, ei::kRotation) = so3::Exp(phi).transpose();
  F.block<3, 3>(ei::kRotation, ei::kGyroBias) = -so3::rightJacobian(phi) * dt;

  const double sa2 = noise.accel_noise_density * noise.accel_noise_density;
  const double sg2 = noise.gyro_noise_density * noise.gyro_noise_density;
  Matrix15& Q = step.Qd;
  Q.setZero();
  Q.block<3, 3>(ei::kPosition, ei::kPosition) = I * sa2 * dt * dt * dt / 3.0;
  Q.block<3, 3>(ei::kPosition, ei::kVelocity) = I * sa2 * dt * dt / 2.0;
  Q.block<3, 3>(ei::kVelocity, ei::kPosition) = I * sa2 * dt * dt / 2.0;
  Q.block<3, 3>(ei::kVelocity, ei::kVelocity) = I * sa2 * dt;
  Q.block<3, 3>(ei::kRotation, ei::kRotation) = I * sg2 * dt;
  Q.block<3, 3>(ei::kGyroBias, ei::kGyroBias) =
      I * noise.gyro_random_walk * noise.gyro_random_walk * dt;
  Q.block<3, 3>(ei::kAccelBias, ei::kAccelBias) =
      I * noise.accel_random_walk * noise.accel_random_walk * dt;
  return step;
}

}  // namespace sirvio

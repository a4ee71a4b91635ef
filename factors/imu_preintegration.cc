#include "factors/imu_preintegration.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/imu_intervals.h"
#include "core/so3.h"

namespace sirvio {

ImuPreintegration::ImuPreintegration(const ImuOptions& imu, const Eigen::Vector3d& gravity_W,
                                     const Eigen::Vector3d& b_g_lin,
                                     const Eigen::Vector3d& b_a_lin,
                                     const PreintegrationOptions& options)
    : imu_(imu), gravity_W_(gravity_W), options_(options), b_g_lin_(b_g_lin), b_a_lin_(b_a_lin) {
  reset();
}

ImuPreintegration::ImuPreintegration(const SensorOptions& sensors,
                                     const Eigen::Vector3d& b_g_lin,
                                     const Eigen::Vector3d& b_a_lin,
                                     const PreintegrationOptions& options)
    : ImuPreintegration(sensors.imu, sensors.gravity_W, b_g_lin, b_a_lin, options) {}

void ImuPreintegration::reset() {
  dt_sum_ = 0.0;
  dq_.setIdentity();
  dR_.setIdentity();
  dv_.setZero();
  dp_.setZero();
  cov_.setZero();
  dR_dbg_.setZero();
  dv_dbg_.setZero();
  dv_dba_.setZero();
  dp_dbg_.setZero();
  dp_dba_.setZero();
  ++revision_;
}

void ImuPreintegration::integrate(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
                                  double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    std::ostringstream s;
    s << "IMU preintegration: interval dt = " << dt << " s must be positive and finite";
    throw Error(s.str());
  }
  if (!gyro.allFinite() || !accel.allFinite())
    throw Error("IMU preintegration: non-finite gyro or accel sample");
  samples_.push_back({gyro, accel, dt});
  propagate(samples_.back());
  ++revision_;
}

void ImuPreintegration::integrate(const std::vector<ImuSample>& samples, double t0, double t1) {
  if (!(t1 > t0)) throw Error("IMU preintegration: window end must be after its start");
  if (samples.empty() || samples.front().t > t0 || samples.back().t < t1) {
    std::ostringstream s;
    s << "IMU preintegration: samples do not cover [" << t0 << ", " << t1 << "]";
    throw Error(s.str());
  }
  // Checked before integrating anything, so a bad stream leaves the preintegration as it was.
  for (size_t k = 1; k < samples.size(); ++k)
    if (samples[k].t < samples[k - 1].t)
      throw Error("IMU preintegration: samples are not time-ordered");
  forEachImuInterval(samples, t0, t1, [this](const ImuSample& s, double dt) {
    integrate(s.gyro, s.accel, dt);
  });
}

void ImuPreintegration::repropagate(const Eigen::Vector3d& b_g_lin,
                                    const Eigen::Vector3d& b_a_lin) {
  b_g_lin_ = b_g_lin;
  b_a_lin_ = b_a_lin;
  reset();
  for (const Sample& s : samples_) propagate(s);
}

bool ImuPreintegration::repropagateIfNeeded(const Eigen::Vector3d& b_g,
                                            const Eigen::Vector3d& b_a) {
  if ((b_g - b_g_lin_).norm() <= options_.gyro_bias_repropagation &&
      (b_a - b_a_lin_).norm() <= options_.accel_bias_repropagation)
    return false;
  repropagate(b_g, b_a);
  return true;
}

void ImuPreintegration::propagate(const Sample& s) {
  const double dt = s.dt;
  const double dt2 = dt * dt;
  const Eigen::Vector3d w = s.gyro - b_g_lin_;
  const Eigen::Vector3d a = s.accel - b_a_lin_;
  const Eigen::Matrix3d dR_step = so3::Exp(w * dt);
  const Eigen::Matrix3d Jr = so3::rightJacobian(w * dt);
  const Eigen::Matrix3d Ra_x = dR_ * so3::skew(a);

  // Noise propagation [F eq. 62]: η_{k+1} = A η_k + B n_a + C n_g over [δθ δv δp].
  Matrix9 A = Matrix9::Identity();
  A.block<3, 3>(0, 0) = dR_step.transpose();
  A.block<3, 3>(3, 0) = -Ra_x * dt;
  A.block<3, 3>(6, 0) = -0.5 * Ra_x * dt2;
  A.block<3, 3>(6, 3) = Eigen::Matrix3d::Identity() * dt;
  Eigen::Matrix<double, 9, 3> B = Eigen::Matrix<double, 9, 3>::Zero();  // accel noise
  B.block<3, 3>(3, 0) = dR_ * dt;
  B.block<3, 3>(6, 0) = 0.5 * dR_ * dt2;
  // Discrete covariances of the white noise held over dt: σ²/dt [F eq. 63 / Sec. VI].
  const double var_g = imu_.gyro_noise_density * imu_.gyro_noise_density / dt;
  const double var_a = imu_.accel_noise_density * imu_.accel_noise_density / dt;
  Matrix9 cov = A * cov_ * A.transpose() + var_a * B * B.transpose();
  cov.block<3, 3>(0, 0) += var_g * Jr * Jr.transpose() * dt2;  // C = [Jr dt; 0; 0]
  cov_ = 0.5 * (cov + cov.transpose());

  // Bias Jacobians [F Appendix B], position first since it uses the old Δv and ΔR.
  dp_dba_ += dv_dba_ * dt - 0.5 * dR_ * dt2;
  dp_dbg_ += dv_dbg_ * dt - 0.5 * Ra_x * dR_dbg_ * dt2;
  dv_dba_ -= dR_ * dt;
  dv_dbg_ -= Ra_x * dR_dbg_ * dt;
  dR_dbg_ = dR_step.transpose() * dR_dbg_ - Jr * dt;

  // Measurements [F eq. 35].
  dp_ += dv_ * dt + 0.5 * dR_ * a * dt2;
  dv_ += dR_ * a * dt;
  dq_ = (dq_ * so3::ExpQuaternion(w * dt)).normalized();
  dR_ = dq_.toRotationMatrix();
  dt_sum_ += dt;
}

Eigen::Matrix3d ImuPreintegration::correctedDeltaR(const Eigen::Vector3d& b_g) const {
  return dR_ * so3::Exp(dR_dbg_ * (b_g - b_g_lin_));
}

Eigen::Vector3d ImuPreintegration::correctedDeltaV(const Eigen::Vector3d& b_g,
                                                   const Eigen::Vector3d& b_a) const {
  return dv_ + dv_dbg_ * (b_g - b_g_lin_) + dv_dba_ * (b_a - b_a_lin_);
}

Eigen::Vector3d ImuPreintegration::correctedDeltaP(const Eigen::Vector3d& b_g,
                                                   const Eigen::Vector3d& b_a) const {
  return dp_ + dp_dbg_ * (b_g - b_g_lin_) + dp_dba_ * (b_a - b_a_lin_);
}

NavState ImuPreintegration::predict(const NavState& si) const {
  const double dt = dt_sum_;
  const Eigen::Matrix3d Ri = si.q_WI.normalized().toRotationMatrix();
  NavState sj = si;
  sj.t = si.t + dt;
  sj.q_WI = so3::toQuaternion(Ri * correctedDeltaR(si.b_g));
  sj.v_WI = si.v_WI + gravity_W_ * dt + Ri * correctedDeltaV(si.b_g, si.b_a);
  sj.p_WI = si.p_WI + si.v_WI * dt + 0.5 * gravity_W_ * dt * dt +
            Ri * correctedDeltaP(si.b_g, si.b_a);
  return sj;
}

Matrix15 ImuPreintegration::residualCovariance() const {
  Matrix15 S = Matrix15::Zero();
  S.topLeftCorner<9, 9>() = cov_;
  const double wg = imu_.gyro_random_walk * imu_.gyro_random_walk * dt_sum_;
  const double wa = imu_.accel_random_walk * imu_.accel_random_walk * dt_sum_;
  S.block<3, 3>(preint_index::kGyroBias, preint_index::kGyroBias) =
      wg * Eigen::Matrix3d::Identity();
  S.block<3, 3>(preint_index::kAccelBias, preint_index::kAccelBias) =
      wa * Eigen::Matrix3d::Identity();
  return S;
}

Matrix15 ImuPreintegration::residualSqrtInformation() const {
  // Σ = L Lᵀ gives Σ⁻¹ = L⁻ᵀ L⁻¹, so U = L⁻¹ (lower triangular; U r is white).
  const Eigen::LLT<Matrix15> llt(residualCovariance());
  if (llt.info() != Eigen::Success)
    throw Error("IMU preintegration: residual covariance is not positive definite "
                "(no samples, or zero noise densities)");
  return llt.matrixL().solve(Matrix15::Identity());
}

}  // namespace sirvio

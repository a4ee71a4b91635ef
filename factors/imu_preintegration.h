#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/config.h"
#include "core/sensor_options.h"
#include "core/types.h"

// On-manifold IMU preintegration between two keyframes i and j (Forster, Carlone, Dellaert,
// Scaramuzza, "On-Manifold Preintegration for Real-Time Visual-Inertial Odometry", T-RO 2017;
// equations cited as [F eq. N]).
//
// The measurements are held constant over each sample interval [F eq. 30]. With the biases
// b̄_g, b̄_a at which the preintegration is linearized:
//   ΔR_{k+1} = ΔR_k Exp((ω̃_k − b̄_g) δt),
//   Δv_{k+1} = Δv_k + ΔR_k (ã_k − b̄_a) δt,
//   Δp_{k+1} = Δp_k + Δv_k δt + ½ ΔR_k (ã_k − b̄_a) δt²            [F eq. 35],
// so that, for the state of I in W at i and j,
//   R_j = R_i ΔR,  v_j = v_i + g Δt + R_i Δv,  p_j = p_i + v_i Δt + ½ g Δt² + R_i Δp.
//
// The 9×9 covariance is in the order [δθ δv δp] (Forster's order, which is also the order of
// the first nine rows of the IMU residual), propagated from the continuous white-noise
// densities σ_g, σ_a with the discrete covariances σ²/δt [F eqs. 62-63].
namespace sirvio {

using Vector9 = Eigen::Matrix<double, 9, 1>;
using Matrix9 = Eigen::Matrix<double, 9, 9>;
using Vector15 = Eigen::Matrix<double, 15, 1>;

// Indices of the preintegrated covariance and of the IMU residual.
namespace preint_index {
constexpr int kRotation = 0;
constexpr int kVelocity = 3;
constexpr int kPosition = 6;
constexpr int kGyroBias = 9;
constexpr int kAccelBias = 12;
}  // namespace preint_index

// When the bias estimate has moved farther than these from the linearization biases, the
// first-order correction [F eq. 44] is no longer trusted and the raw samples are integrated
// again (the thresholds of VINS-Mono's IMUFactor).
struct PreintegrationOptions {
  double gyro_bias_repropagation = 0.01;   // rad/s
  double accel_bias_repropagation = 0.10;  // m/s²

  template <class V>
  void visit(V& v) {
    v.field("gyro_bias_repropagation", gyro_bias_repropagation,
            "re-preintegrate when |b_g - b_g,lin| exceeds this, rad/s", Check::positive());
    v.field("accel_bias_repropagation", accel_bias_repropagation,
            "re-preintegrate when |b_a - b_a,lin| exceeds this, m/s^2", Check::positive());
  }
};

class ImuPreintegration {
 public:
  struct Sample {
    Eigen::Vector3d gyro;
    Eigen::Vector3d accel;
    double dt;
  };

  // `imu` gives the noise densities and bias random walks, `gravity_W` is g in W (Mars by
  // default in SensorOptions), b_g_lin and b_a_lin the linearization biases.
  ImuPreintegration(const ImuOptions& imu, const Eigen::Vector3d& gravity_W,
                    const Eigen::Vector3d& b_g_lin, const Eigen::Vector3d& b_a_lin,
                    const PreintegrationOptions& options = {});
  ImuPreintegration(const SensorOptions& sensors, const Eigen::Vector3d& b_g_lin,
                    const Eigen::Vector3d& b_a_lin, const PreintegrationOptions& options = {});

  // Adds one interval of length dt > 0 over which gyro and accel are held constant; keeps
  // the raw sample for re-preintegration. Throws Error for a non-positive or non-finite dt.
  void integrate(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, double dt);

  // Integrates a time-ordered IMU stream over [t0, t1]: sample k is held over
  // [t_k, t_{k+1}), clipped to the window; the sample at or before t0 covers the start.
  // Throws Error when the stream does not cover [t0, t1] or t1 <= t0.
  void integrate(const std::vector<ImuSample>& samples, double t0, double t1);

  // Integrates the stored samples again at new linearization biases.
  void repropagate(const Eigen::Vector3d& b_g_lin, const Eigen::Vector3d& b_a_lin);
  // repropagate() when the biases moved past the thresholds; returns whether it did.
  bool repropagateIfNeeded(const Eigen::Vector3d& b_g, const Eigen::Vector3d& b_a);

  // Preintegrated measurements at the linearization biases.
  double deltaTime() const { return dt_sum_; }
  const Eigen::Matrix3d& deltaR() const { return dR_; }
  const Eigen::Vector3d& deltaV() const { return dv_; }
  const Eigen::Vector3d& deltaP() const { return dp_; }
  // 9×9 covariance of [δθ δv δp].
  const Matrix9& covariance() const { return cov_; }

  // First-order bias correction [F eq. 44] to biases b_g, b_a.
  Eigen::Matrix3d correctedDeltaR(const Eigen::Vector3d& b_g) const;
  Eigen::Vector3d correctedDeltaV(const Eigen::Vector3d& b_g, const Eigen::Vector3d& b_a) const;
  Eigen::Vector3d correctedDeltaP(const Eigen::Vector3d& b_g, const Eigen::Vector3d& b_a) const;

  // The state at j predicted from the state at i, with the deltas corrected to the biases of
  // state_i (which are carried over): R_j = R_i ΔR, v_j = v_i + gΔt + R_i Δv,
  // p_j = p_i + v_i Δt + ½ g Δt² + R_i Δp. The smoother's initial guess for a new keyframe.
  NavState predict(const NavState& state_i) const;

  // Bias Jacobians [F Appendix B].
  const Eigen::Matrix3d& dR_dbg() const { return dR_dbg_; }
  const Eigen::Matrix3d& dv_dbg() const { return dv_dbg_; }
  const Eigen::Matrix3d& dv_dba() const { return dv_dba_; }
  const Eigen::Matrix3d& dp_dbg() const { return dp_dbg_; }
  const Eigen::Matrix3d& dp_dba() const { return dp_dba_; }

  // 15×15 covariance of the IMU residual [r_ΔR r_Δv r_Δp r_bg r_ba]: the preintegrated
  // covariance and the bias random walks σ_bg² Δt, σ_ba² Δt [F eq. 48].
  Matrix15 residualCovariance() const;
  // Square-root information W = L⁻¹ for Σ = L Lᵀ (lower triangular), so WᵀW = Σ⁻¹ and the
  // whitened residual W r has unit covariance. Throws Error when Σ is not positive definite.
  Matrix15 residualSqrtInformation() const;

  const Eigen::Vector3d& gyroBiasLin() const { return b_g_lin_; }
  const Eigen::Vector3d& accelBiasLin() const { return b_a_lin_; }
  const Eigen::Vector3d& gravity() const { return gravity_W_; }
  const ImuOptions& imuOptions() const { return imu_; }
  const std::vector<Sample>& samples() const { return samples_; }
  // Incremented by every change, so a cost function can tell that it holds a stale copy.
  uint64_t revision() const { return revision_; }

 private:
  void reset();
  void propagate(const Sample& s);

  ImuOptions imu_;
  Eigen::Vector3d gravity_W_;
  PreintegrationOptions options_;
  Eigen::Vector3d b_g_lin_, b_a_lin_;
  std::vector<Sample> samples_;
  uint64_t revision_ = 0;

  double dt_sum_ = 0.0;
  Eigen::Quaterniond dq_;  // ΔR, kept as a unit quaternion so round-off cannot skew it
  Eigen::Matrix3d dR_;
  Eigen::Vector3d dv_, dp_;
  Matrix9 cov_;
  Eigen::Matrix3d dR_dbg_, dv_dbg_, dv_dba_, dp_dbg_, dp_dba_;
};

}  // namespace sirvio

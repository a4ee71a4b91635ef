#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "core/so3.h"
#include "core/types.h"

// Analytic IMU motion for the factor tests: a constant body rate ω_I and a constant world
// acceleration a_W, so R(t) = R₀ Exp(ω t), v(t) = v₀ + a_W t, p(t) = p₀ + v₀ t + ½ a_W t².
// Sampled at t_k and held over [t_k, t_{k+1}), the preintegration of this motion is exact:
// ΔR_k (f_k − b_a) = R_iᵀ (a_W − g) at every sample, the same constant as in continuous time.
namespace sirvio::test {

// Tolerances of the tests that integrate this motion exactly, where only round-off is left:
// about 100 steps (0.5 s at 200 Hz) of a few ulps of each quantity's size (rotation ~1 rad,
// ulp 2e-16; velocity ~60 m/s, ulp 1e-14; position ~5 km, ulp 1e-12; time sums ~1 s), with one
// to two orders of magnitude of headroom. A wrong term of the model is orders larger.
constexpr double kRoundOffRotation = 1e-12;  // rad
constexpr double kRoundOffVelocity = 1e-10;  // m/s
constexpr double kRoundOffPosition = 1e-9;   // m
constexpr double kRoundOffTime = 1e-12;      // s

struct ConstantRateMotion {
  Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d v0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_I = Eigen::Vector3d::Zero();
  Eigen::Vector3d g_W = Eigen::Vector3d(0.0, 0.0, -3.721);
  Eigen::Vector3d b_g = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_a = Eigen::Vector3d::Zero();

  NavState at(double t) const {
    NavState s;
    s.t = t;
    s.q_WI = (q0 * so3::ExpQuaternion(w_I * t)).normalized();
    s.v_WI = v0 + a_W * t;
    s.p_WI = p0 + v0 * t + 0.5 * a_W * t * t;
    s.b_g = b_g;
    s.b_a = b_a;
    return s;
  }

  ImuSample imu(double t) const {
    ImuSample s;
    s.t = t;
    s.gyro = w_I + b_g;
    s.accel = at(t).q_WI.toRotationMatrix().transpose() * (a_W - g_W) + b_a;
    return s;
  }

  // Samples at t0 + k / rate up to and including the first at or after t1.
  std::vector<ImuSample> samples(double t0, double t1, double rate) const {
    std::vector<ImuSample> out;
    for (int k = 0;; ++k) {
      const double t = t0 + k / rate;
      out.push_back(imu(t));
      if (t >= t1 - 1e-12) break;
    }
    return out;
  }

  // A descent-like random motion; `rate` bounds the body rate (tiny values probe the
  // small-angle branches).
  static ConstantRateMotion random(std::mt19937_64& rng, double rate = 0.5) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    ConstantRateMotion m;
    m.q0 = so3::ExpQuaternion(Eigen::Vector3d(u(rng), u(rng), u(rng)) * 1.5);
    m.p0 = Eigen::Vector3d(100 * u(rng), 100 * u(rng), 5000 + 1000 * u(rng));
    m.v0 = Eigen::Vector3d(20 * u(rng), 20 * u(rng), -56 + 5 * u(rng));
    m.a_W = Eigen::Vector3d(u(rng), u(rng), u(rng));
    m.w_I = Eigen::Vector3d(u(rng), u(rng), u(rng)) * rate;
    m.b_g = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.01;
    m.b_a = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.1;
    return m;
  }
};

}  // namespace sirvio::test

#pragma once

#include <Eigen/Core>
#include <random>

#include "backend_ekf/ekf_state.h"
#include "core/so3.h"

// A small EKF state for the backend_ekf tests: a nadir-looking IMU at 1000 m moving at
// 50 m/s, three clones 0.1 s apart, and features on the ground anchored to the first two,
// built through the state's own operations.
namespace sirvio::test {

inline Eigen::Quaterniond nadir() {
  // Camera z = −W z (T_IC identity): a rotation of π about x.
  return Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
}

// T ⊞ d for a pose and its tangent [δp δθ] (factors/pose_manifold.h convention).
inline Eigen::Isometry3d perturbedPose(const Eigen::Isometry3d& T, const Eigen::VectorXd& d) {
  Eigen::Isometry3d out = T;
  out.translation() += d.head<3>();
  out.linear() = T.linear() * so3::Exp(d.segment<3>(3));
  return out;
}

// x ⊞ d for the IMU state and its error [δp δv δθ δb_g δb_a].
inline NavState perturbedNav(const NavState& x, const Eigen::VectorXd& d) {
  return boxplus(x, Vector15(d));
}

// State with clones at 0, 0.1, 0.2 s (ns keys 0, 1e8, 2e8) and `features` ground points
// anchored alternately at the first two clones.
inline EkfState testState(int features, uint64_t seed, const Eigen::Isometry3d& T_IC) {
  EkfState s;
  NavState x;
  x.p_WI = Eigen::Vector3d(10.0, -5.0, 1000.0);
  x.v_WI = Eigen::Vector3d(50.0, 3.0, -2.0);
  x.q_WI = nadir() * so3::ExpQuaternion(Eigen::Vector3d(0.02, -0.01, 0.3));
  s.reset(x, Matrix15::Identity() * 1e-2);
  for (int k = 0; k < 3; ++k) {
    NavState xk = s.imu();
    xk.p_WI = x.p_WI + 0.1 * k * x.v_WI;
    xk.q_WI = x.q_WI * so3::ExpQuaternion(Eigen::Vector3d(0.003, 0.002, -0.004) * k);
    s.propagate(xk, Matrix15::Identity(), Matrix15::Identity() * 1e-3);
    s.addClone(static_cast<int64_t>(k) * 100000000);
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-300.0, 300.0);
  for (int i = 0; i < features; ++i) {
    const int64_t anchor = (i % 2) * 100000000;
    const Eigen::Vector3d p_W(x.p_WI.x() + u(rng), x.p_WI.y() + u(rng), 0.2 * u(rng));
    FeatureBlock f;
    f.track_id = 100 + i;
    f.anchor_ns = anchor;
    f.f = featureFromWorldPoint(p_W, s.clone(anchor)->T_WI, T_IC);
    s.addFeature(f, Eigen::MatrixXd::Zero(3, s.dim()), Eigen::Matrix3d::Identity() * 1e-6);
  }
  return s;
}

}  // namespace sirvio::test

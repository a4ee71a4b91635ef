#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <random>
#include <vector>

#include "core/so3.h"
#include "factors/anchored_inverse_depth.h"
#include "factors/pose_manifold.h"
#include "test/support/gradient_check.h"
#include "test/support/jacobian_check.h"
#include "test/support/random.h"

// Shared scene helpers for the visual factor tests: a descending helicopter whose camera looks
// down (Mars descent geometry, docs/architecture.md), perturbations matching the pose
// manifold, and a column-scaled use of jacobianNear.
namespace sirvio::test {

using Vector6 = Eigen::Matrix<double, 6, 1>;

inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

inline Eigen::Vector3d randomVector(std::mt19937_64& rng, double scale) {
  return uniformVector<3>(rng, scale);
}

// A rotation by an angle of at most max_angle about a random axis.
inline Eigen::Matrix3d randomRotation(std::mt19937_64& rng, double max_angle) {
  Eigen::Vector3d axis = randomVector(rng, 1.0);
  if (axis.norm() < 1e-3) axis = Eigen::Vector3d::UnitX();
  return so3::Exp(axis.normalized() * uniform(rng, 0.0, max_angle));
}

inline Eigen::Isometry3d makePose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

// T ⊞ δ with the pose manifold's convention: p + δp, R·Exp(δθ).
inline Eigen::Isometry3d perturb(const Eigen::Isometry3d& T, const Eigen::VectorXd& delta) {
  return makePose(T.linear() * so3::Exp(delta.tail<3>()), T.translation() + delta.head<3>());
}

// The camera looking straight down with the IMU level: R_IC maps the camera's
// (x right, y down, z forward) onto the IMU's (x, −y, −z).
inline Eigen::Matrix3d nadirCameraInImu() {
  return Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
}

// A camera-IMU extrinsic near the nadir mount, with a lever arm of tens of centimetres.
inline Eigen::Isometry3d randomExtrinsics(std::mt19937_64& rng, double max_angle = 0.1) {
  return makePose(nadirCameraInImu() * randomRotation(rng, max_angle), randomVector(rng, 0.3));
}

// An IMU pose at `altitude` over the origin region, tilted by at most max_tilt.
inline Eigen::Isometry3d randomImuPose(std::mt19937_64& rng, double altitude, double max_tilt) {
  const Eigen::Matrix3d yaw =
      Eigen::AngleAxisd(uniform(rng, -M_PI, M_PI), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return makePose(yaw * randomRotation(rng, max_tilt),
                  Eigen::Vector3d(uniform(rng, -500, 500), uniform(rng, -500, 500), altitude));
}

// The 7-double pose block of T.
inline std::vector<double> poseBlock(const Eigen::Isometry3d& T) {
  std::vector<double> x(7);
  setPose(T.translation(), so3::toQuaternion(T.linear()), x.data());
  return x;
}

// expectJacobianNear on the reparameterization δ = S·δ' (S = diag(scales)): J·S against the
// numeric Jacobian of δ' ↦ f(S·δ'). Scales bring each column to the size of its effect
// (metres of position against radians, ρ against its own magnitude), so that the shared
// tolerance rel_tol·max(1, |J|max) is relative for every column and the step stays small
// against each variable's scale (a step of 1e-4 on ρ = 1e-5 would cross zero).
inline ::testing::AssertionResult scaledJacobianNear(const Eigen::MatrixXd& J,
                                                     const VectorFunction& f,
                                                     const Eigen::VectorXd& scales,
                                                     double rel_tol = 1e-6) {
  const VectorFunction f_scaled = [&](const Eigen::VectorXd& d) {
    return f(Eigen::VectorXd(scales.asDiagonal() * d));
  };
  return jacobianNear(Eigen::MatrixXd(J * scales.asDiagonal()), f_scaled,
                      static_cast<int>(scales.size()), rel_tol);
}

// Scene builders draw again when a draw is unusable (a point behind a camera); so many draws
// failing in a row means the builder is broken, and it throws, which fails the test.
constexpr int kMaxSceneDraws = 100;

// GradientChecker options of the visual factors: a pose shared by beam and facet moves both
// rigidly, so a whole block can be round-off; judge every block against the whole Jacobian.
inline GradientCheckOptions visualGradientCheck() {
  GradientCheckOptions o;
  o.whole_jacobian_scale = true;
  return o;
}

}  // namespace sirvio::test

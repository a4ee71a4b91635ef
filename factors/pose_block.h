#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/types.h"

// The layout of the parameter blocks of factors/ and the one place that reads and writes
// them: a pose block is 7 doubles [p_x p_y p_z q_x q_y q_z q_w] (Eigen's quaternion coeff
// order) on PoseManifold (factors/pose_manifold.h); a speed-bias block is 9 doubles
// [v_WI b_g b_a], Euclidean.
namespace sirvio {

constexpr int kPoseAmbientSize = 7;
constexpr int kPoseTangentSize = 6;
constexpr int kSpeedBiasSize = 9;

// Views of a pose block; q is normalized on read, since Ceres line searches and numeric
// checks may hand over slightly non-unit quaternions.
inline Eigen::Vector3d posePosition(const double* x) { return Eigen::Vector3d(x[0], x[1], x[2]); }
inline Eigen::Quaterniond poseQuaternion(const double* x) {
  return Eigen::Quaterniond(x[6], x[3], x[4], x[5]).normalized();
}
// Writes [p, q.coeffs()] into a 7-double block.
void setPose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, double* x);

// The transform held in a pose block, with q normalized.
Eigen::Isometry3d isometryFromPoseBlock(const double* x);

// A NavState from a pose block and a speed-bias block (NavState::t is left 0).
NavState navStateFromBlocks(const double* pose, const double* speed_bias);
// The inverse: fills the pose and speed-bias blocks from a NavState.
void navStateToBlocks(const NavState& state, double* pose, double* speed_bias);

}  // namespace sirvio

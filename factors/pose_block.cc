#include "factors/pose_block.h"

namespace sirvio {

void setPose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, double* x) {
  x[0] = p.x();
  x[1] = p.y();
  x[2] = p.z();
  x[3] = q.x();
  x[4] = q.y();
  x[5] = q.z();
  x[6] = q.w();
}

Eigen::Isometry3d isometryFromPoseBlock(const double* x) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = poseQuaternion(x).toRotationMatrix();
  T.translation() = posePosition(x);
  return T;
}

NavState navStateFromBlocks(const double* pose, const double* speed_bias) {
  NavState s;
  s.p_WI = posePosition(pose);
  s.q_WI = poseQuaternion(pose);
  s.v_WI = Eigen::Vector3d(speed_bias[0], speed_bias[1], speed_bias[2]);
  s.b_g = Eigen::Vector3d(speed_bias[3], speed_bias[4], speed_bias[5]);
  s.b_a = Eigen::Vector3d(speed_bias[6], speed_bias[7], speed_bias[8]);
  return s;
}

void navStateToBlocks(const NavState& state, double* pose, double* speed_bias) {
  setPose(state.p_WI, state.q_WI.normalized(), pose);
  Eigen::Map<Eigen::Matrix<double, kSpeedBiasSize, 1>> sb(speed_bias);
  sb << state.v_WI, state.b_g, state.b_a;
}

}  // namespace sirvio

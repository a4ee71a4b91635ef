#include "backend_sliding/predicted_covariance.h"

#include "core/so3.h"

namespace sirvio {

namespace e = error_index;
namespace f = preint_index;

Matrix15 predictionTransition(const NavState& state_i, const ImuPreintegration& pre) {
  const Eigen::Matrix3d R_i = state_i.q_WI.normalized().toRotationMatrix();
  const Eigen::Matrix3d dR = pre.correctedDeltaR(state_i.b_g);
  const Eigen::Vector3d dv = pre.correctedDeltaV(state_i.b_g, state_i.b_a);
  const Eigen::Vector3d dp = pre.correctedDeltaP(state_i.b_g, state_i.b_a);
  Matrix15 Phi = Matrix15::Identity();
  Phi.block<3, 3>(e::kPosition, e::kVelocity) = pre.deltaTime() * Eigen::Matrix3d::Identity();
  Phi.block<3, 3>(e::kPosition, e::kRotation) = -R_i * so3::skew(dp);
  Phi.block<3, 3>(e::kPosition, e::kGyroBias) = R_i * pre.dp_dbg();
  Phi.block<3, 3>(e::kPosition, e::kAccelBias) = R_i * pre.dp_dba();
  Phi.block<3, 3>(e::kVelocity, e::kRotation) = -R_i * so3::skew(dv);
  Phi.block<3, 3>(e::kVelocity, e::kGyroBias) = R_i * pre.dv_dbg();
  Phi.block<3, 3>(e::kVelocity, e::kAccelBias) = R_i * pre.dv_dba();
  Phi.block<3, 3>(e::kRotation, e::kRotation) = dR.transpose();
  Phi.block<3, 3>(e::kRotation, e::kGyroBias) = pre.dR_dbg();
  return Phi;
}

Matrix15 predictedCovariance(const Matrix15& P_i, const NavState& state_i,
                             const ImuPreintegration& pre) {
  const Matrix15 Phi = predictionTransition(state_i, pre);
  // The preintegration's noise from Forster's [δθ δv δp] order (and its frame i for v and p)
  // into the state's [δp δv δθ] in W; the bias random walks as in the IMU factor.
  const Eigen::Matrix3d R_i = state_i.q_WI.normalized().toRotationMatrix();
  const Matrix15 S = pre.residualCovariance();
  Matrix15 G = Matrix15::Zero();
  G.block<3, 3>(e::kPosition, f::kPosition) = R_i;
  G.block<3, 3>(e::kVelocity, f::kVelocity) = R_i;
  G.block<3, 3>(e::kRotation, f::kRotation) = Eigen::Matrix3d::Identity();
  G.block<3, 3>(e::kGyroBias, f::kGyroBias) = Eigen::Matrix3d::Identity();
  G.block<3, 3>(e::kAccelBias, f::kAccelBias) = Eigen::Matrix3d::Identity();
  const Matrix15 P_j = Phi * P_i * Phi.transpose() + G * S * G.transpose();
  return 0.5 * (P_j + P_j.transpose());
}

}  // namespace sirvio

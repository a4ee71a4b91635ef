#include "factors/imu_factor.h"

#include "core/so3.h"
#include "factors/pose_manifold.h"

namespace sirvio {

namespace pi = preint_index;

Vector15 imuResidual(const ImuPreintegration& preint, const NavState& si, const NavState& sj,
                     Matrix15x6* J_pose_i, Matrix15x9* J_speed_bias_i, Matrix15x6* J_pose_j,
                     Matrix15x9* J_speed_bias_j) {
  const double dt = preint.deltaTime();
  const Eigen::Vector3d& g = preint.gravity();
  const Eigen::Matrix3d Ri = si.q_WI.normalized().toRotationMatrix();
  const Eigen::Matrix3d Rj = sj.q_WI.normalized().toRotationMatrix();
  const Eigen::Matrix3d RiT = Ri.transpose();

  // The deltas corrected to the biases at i [F eq. 44].
  const Eigen::Matrix3d dR_corr = preint.correctedDeltaR(si.b_g);
  const Eigen::Vector3d dv_corr = preint.correctedDeltaV(si.b_g, si.b_a);
  const Eigen::Vector3d dp_corr = preint.correctedDeltaP(si.b_g, si.b_a);

  const Eigen::Matrix3d E = dR_corr.transpose() * RiT * Rj;
  const Eigen::Vector3d v_term = RiT * (sj.v_WI - si.v_WI - g * dt);
  const Eigen::Vector3d p_term = RiT * (sj.p_WI - si.p_WI - si.v_WI * dt - 0.5 * g * dt * dt);

  Vector15 r;
  r.segment<3>(pi::kRotation) = so3::Log(E);
  r.segment<3>(pi::kVelocity) = v_term - dv_corr;
  r.segment<3>(pi::kPosition) = p_term - dp_corr;
  r.segment<3>(pi::kGyroBias) = sj.b_g - si.b_g;
  r.segment<3>(pi::kAccelBias) = sj.b_a - si.b_a;

  if (!J_pose_i && !J_speed_bias_i && !J_pose_j && !J_speed_bias_j) return r;
  const Eigen::Matrix3d Jr_inv = so3::rightJacobianInverse(r.segment<3>(pi::kRotation));
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();

  // Pose tangent [δp δθ]: p + δp (world frame), R Exp(δθ).
  if (J_pose_i) {
    Matrix15x6& J = *J_pose_i;
    J.setZero();
    J.block<3, 3>(pi::kRotation, 3) = -Jr_inv * Rj.transpose() * Ri;
    J.block<3, 3>(pi::kVelocity, 3) = so3::skew(v_term);
    J.block<3, 3>(pi::kPosition, 0) = -RiT;
    J.block<3, 3>(pi::kPosition, 3) = so3::skew(p_term);
  }
  if (J_pose_j) {
    Matrix15x6& J = *J_pose_j;
    J.setZero();
    J.block<3, 3>(pi::kRotation, 3) = Jr_inv;
    J.block<3, 3>(pi::kPosition, 0) = RiT;
  }
  // Speed-bias tangent [δv δb_g δb_a].
  if (J_speed_bias_i) {
    Matrix15x9& J = *J_speed_bias_i;
    J.setZero();
    // ΔR(b_g + ε) = ΔR(b_g) Exp(Jr(φ_bg) ∂ΔR/∂b_g ε)  [F eq. 47 / Appendix C].
    const Eigen::Vector3d phi_bg = preint.dR_dbg() * (si.b_g - preint.gyroBiasLin());
    J.block<3, 3>(pi::kRotation, 3) =
        -Jr_inv * E.transpose() * so3::rightJacobian(phi_bg) * preint.dR_dbg();
    J.block<3, 3>(pi::kVelocity, 0) = -RiT;
    J.block<3, 3>(pi::kVelocity, 3) = -preint.dv_dbg();
    J.block<3, 3>(pi::kVelocity, 6) = -preint.dv_dba();
    J.block<3, 3>(pi::kPosition, 0) = -RiT * dt;
    J.block<3, 3>(pi::kPosition, 3) = -preint.dp_dbg();
    J.block<3, 3>(pi::kPosition, 6) = -preint.dp_dba();
    J.block<3, 3>(pi::kGyroBias, 3) = -I;
    J.block<3, 3>(pi::kAccelBias, 6) = -I;
  }
  if (J_speed_bias_j) {
    Matrix15x9& J = *J_speed_bias_j;
    J.setZero();
    J.block<3, 3>(pi::kVelocity, 0) = RiT;
    J.block<3, 3>(pi::kGyroBias, 3) = I;
    J.block<3, 3>(pi::kAccelBias, 6) = I;
  }
  return r;
}

ImuCostFunction::ImuCostFunction(std::shared_ptr<const ImuPreintegration> preint)
    : preint_(std::move(preint)),
      revision_(preint_->revision()),
      sqrt_information_(preint_->residualSqrtInformation()) {}

bool ImuCostFunction::Evaluate(double const* const* parameters, double* residuals,
                               double** jacobians) const {
  if (preint_->revision() != revision_) return false;  // re-preintegrated: stale weights
  const NavState si = navStateFromBlocks(parameters[0], parameters[1]);
  const NavState sj = navStateFromBlocks(parameters[2], parameters[3]);
  Matrix15x6 Jpi, Jpj;
  Matrix15x9 Jsi, Jsj;
  const bool want = jacobians != nullptr;
  const Vector15 r = imuResidual(*preint_, si, sj, want && jacobians[0] ? &Jpi : nullptr,
                                 want && jacobians[1] ? &Jsi : nullptr,
                                 want && jacobians[2] ? &Jpj : nullptr,
                                 want && jacobians[3] ? &Jsj : nullptr);
  // W = L⁻¹ is lower triangular; the triangular products halve the whitening cost.
  const auto W = sqrt_information_.triangularView<Eigen::Lower>();
  Eigen::Map<Vector15> residual_out(residuals);
  residual_out = W * r;
  if (!want) return true;
  using Ambient15x7 = Eigen::Matrix<double, 15, 7, Eigen::RowMajor>;
  using Ambient15x9 = Eigen::Matrix<double, 15, 9, Eigen::RowMajor>;
  // Tangent Jacobians to the ambient ones Ceres expects: J_t · MinusJacobian(x).
  if (jacobians[0]) {
    Eigen::Map<Ambient15x7> J(jacobians[0]);
    J = Matrix15x6(W * Jpi) * poseMinusJacobian(parameters[0]);
  }
  if (jacobians[1]) {
    Eigen::Map<Ambient15x9> J(jacobians[1]);
    J = W * Jsi;
  }
  if (jacobians[2]) {
    Eigen::Map<Ambient15x7> J(jacobians[2]);
    J = Matrix15x6(W * Jpj) * poseMinusJacobian(parameters[2]);
  }
  if (jacobians[3]) {
    Eigen::Map<Ambient15x9> J(jacobians[3]);
    J = W * Jsj;
  }
  return true;
}

}  // namespace sirvio

#include "factors/reprojection_factor.h"

#include <cassert>

#include "core/so3.h"
#include "factors/pose_manifold.h"

namespace sirvio {

namespace {

// Writes the whitened tangent Jacobian of a pose block as Ceres' row-major ambient one.
void writePoseJacobian(const Matrix26& J_tangent, double inv_sigma, const double* x,
                       double* out) {
  Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>>{out} =
      inv_sigma * J_tangent * poseMinusJacobian(x);
}

bool evaluateReprojection(const Eigen::Vector2d& z_meas, double inv_sigma,
                          const Eigen::Isometry3d& T_IC, double const* const* parameters,
                          double* residuals, double** jacobians, double* J_extrinsic_out,
                          const double* extrinsic_block) {
  const Eigen::Isometry3d T_WIa = isometryFromPoseBlock(parameters[0]);
  const Eigen::Isometry3d T_WIj = isometryFromPoseBlock(parameters[1]);
  const InverseDepthFeature f(parameters[2]);
  Matrix26 J_a, J_j, J_x;
  Matrix23 J_f;
  const bool want = jacobians != nullptr;
  Eigen::Vector2d r;
  if (!reprojectionResidual(z_meas, f, T_WIa, T_WIj, T_IC, &r,
                            want && jacobians[0] ? &J_a : nullptr,
                            want && jacobians[1] ? &J_j : nullptr,
                            want && jacobians[2] ? &J_f : nullptr,
                            J_extrinsic_out ? &J_x : nullptr)) {
    return false;
  }
  Eigen::Map<Eigen::Vector2d>{residuals} = inv_sigma * r;
  if (!want) return true;
  if (jacobians[0]) writePoseJacobian(J_a, inv_sigma, parameters[0], jacobians[0]);
  if (jacobians[1]) writePoseJacobian(J_j, inv_sigma, parameters[1], jacobians[1]);
  if (jacobians[2]) {
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>>{jacobians[2]} = inv_sigma * J_f;
  }
  if (J_extrinsic_out) writePoseJacobian(J_x, inv_sigma, extrinsic_block, J_extrinsic_out);
  return true;
}

}  // namespace

// h = R_ICᵀ (g − ρ p_IC), g = R_WIjᵀ q, q = R_WIa m + ρ (p_WIa − p_WIj), m = R_IC b + ρ p_IC:
// m is ρ·(point in I_a), q is ρ·(point relative to I_j) in W, g is ρ·(point in I_j).
// Expanding gives R_CjCa b + ρ p_CjCa; the nested form makes every Jacobian one product.
bool reprojectionResidual(const Eigen::Vector2d& z_meas, const InverseDepthFeature& f,
                          const Eigen::Isometry3d& T_WIa, const Eigen::Isometry3d& T_WIj,
                          const Eigen::Isometry3d& T_IC, Eigen::Vector2d* residual,
                          Matrix26* J_anchor, Matrix26* J_observer, Matrix23* J_feature,
                          Matrix26* J_extrinsic) {
  assert(residual != nullptr);
  if (f.rho < 0.0) return false;
  const Eigen::Matrix3d& R_WIa = T_WIa.linear();
  const Eigen::Matrix3d& R_WIj = T_WIj.linear();
  const Eigen::Matrix3d& R_IC = T_IC.linear();
  const Eigen::Vector3d& p_IC = T_IC.translation();
  const Eigen::Vector3d b = f.bearing();

  const Eigen::Vector3d m = R_IC * b + f.rho * p_IC;
  const Eigen::Vector3d q = R_WIa * m + f.rho * (T_WIa.translation() - T_WIj.translation());
  const Eigen::Vector3d g = R_WIj.transpose() * q;
  const Eigen::Vector3d h = R_IC.transpose() * (g - f.rho * p_IC);
  if (!(h.z() > 0.0)) return false;

  const double inv_z = 1.0 / h.z();
  const Eigen::Vector2d uv(h.x() * inv_z, h.y() * inv_z);
  *residual = z_meas - uv;
  if (!J_anchor && !J_observer && !J_feature && !J_extrinsic) return true;

  // ∂r/∂h = −∂π/∂h.
  Matrix23 J_r_h;
  J_r_h << -inv_z, 0.0, uv.x() * inv_z,
           0.0, -inv_z, uv.y() * inv_z;
  const Eigen::Matrix3d R_CI = R_IC.transpose();
  const Eigen::Matrix3d R_CjW = R_CI * R_WIj.transpose();
  const Matrix23 J_r_W = J_r_h * R_CjW;  // ∂r/∂q

  if (J_anchor) {
    J_anchor->leftCols<3>() = f.rho * J_r_W;
    J_anchor->rightCols<3>() = -J_r_W * R_WIa * so3::skew(m);
  }
  if (J_observer) {
    J_observer->leftCols<3>() = -f.rho * J_r_W;
    // (R Exp(δθ))ᵀ q ≈ g + [g]× δθ.
    J_observer->rightCols<3>() = J_r_h * R_CI * so3::skew(g);
  }
  Eigen::Matrix3d R_CjCa;
  if (J_feature || J_extrinsic) R_CjCa = R_CjW * R_WIa * R_IC;
  if (J_feature) {
    // ∂h/∂ρ = p_CjCa, the anchor camera's origin seen from camera j.
    const Eigen::Vector3d p_CjCa =
        R_CI * (R_WIj.transpose() * (R_WIa * p_IC + T_WIa.translation() - T_WIj.translation()) -
                p_IC);
    J_feature->leftCols<2>() = J_r_h * R_CjCa.leftCols<2>();
    J_feature->col(2) = J_r_h * p_CjCa;
  }
  if (J_extrinsic) {
    J_extrinsic->leftCols<3>() = f.rho * J_r_h * (R_CjW * R_WIa - R_CI);
    J_extrinsic->rightCols<3>() = J_r_h * (so3::skew(h) - R_CjCa * so3::skew(b));
  }
  return true;
}

Eigen::Vector2d anchorReprojectionResidual(const Eigen::Vector2d& z_meas,
                                           const InverseDepthFeature& f, Matrix23* J_feature) {
  if (J_feature) {
    J_feature->setZero();
    (*J_feature)(0, 0) = -1.0;
    (*J_feature)(1, 1) = -1.0;
  }
  return z_meas - Eigen::Vector2d(f.alpha, f.beta);
}

ReprojectionCostFunction::ReprojectionCostFunction(const Eigen::Vector2d& z_meas, double sigma,
                                                   const Eigen::Isometry3d& T_IC)
    : z_meas_(z_meas), inv_sigma_(1.0 / sigma), T_IC_(T_IC) {
  assert(sigma > 0.0);
}

bool ReprojectionCostFunction::Evaluate(double const* const* parameters, double* residuals,
                                        double** jacobians) const {
  return evaluateReprojection(z_meas_, inv_sigma_, T_IC_, parameters, residuals, jacobians,
                              nullptr, nullptr);
}

ReprojectionExtrinsicsCostFunction::ReprojectionExtrinsicsCostFunction(
    const Eigen::Vector2d& z_meas, double sigma)
    : z_meas_(z_meas), inv_sigma_(1.0 / sigma) {
  assert(sigma > 0.0);
}

bool ReprojectionExtrinsicsCostFunction::Evaluate(double const* const* parameters,
                                                  double* residuals, double** jacobians) const {
  const Eigen::Isometry3d T_IC = isometryFromPoseBlock(parameters[3]);
  return evaluateReprojection(z_meas_, inv_sigma_, T_IC, parameters, residuals, jacobians,
                              jacobians ? jacobians[3] : nullptr, parameters[3]);
}

AnchorReprojectionCostFunction::AnchorReprojectionCostFunction(const Eigen::Vector2d& z_meas,
                                                               double sigma)
    : z_meas_(z_meas), inv_sigma_(1.0 / sigma) {
  assert(sigma > 0.0);
}

bool AnchorReprojectionCostFunction::Evaluate(double const* const* parameters,
                                              double* residuals, double** jacobians) const {
  Matrix23 J_f;
  const bool want = jacobians && jacobians[0];
  const Eigen::Vector2d r =
      anchorReprojectionResidual(z_meas_, InverseDepthFeature(parameters[0]), want ? &J_f : nullptr);
  Eigen::Map<Eigen::Vector2d>{residuals} = inv_sigma_ * r;
  if (want) {
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>>{jacobians[0]} = inv_sigma_ * J_f;
  }
  return true;
}

}  // namespace sirvio

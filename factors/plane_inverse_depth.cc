#include "factors/plane_inverse_depth.h"

#include <cmath>

#include "core/so3.h"

namespace sirvio {

VerticalComponent verticalComponentInW(const Eigen::Matrix3d& R_WIa, const Eigen::Matrix3d& R_IC,
                                       const Eigen::Vector3d& v_C) {
  const Eigen::Vector3d v_I = R_IC * v_C;
  VerticalComponent out;
  out.value = R_WIa.row(2).dot(v_I);
  out.J_theta = -R_WIa.row(2) * so3::skew(v_I);
  return out;
}

PlaneDepth planeInverseDepth(const Eigen::Isometry3d& T_WIa, const Eigen::Isometry3d& T_IC,
                             const Eigen::Vector2d& z, double h,
                             const std::optional<double>& range, const LrfBeam& beam) {
  const Eigen::Matrix3d& R_WI = T_WIa.linear();
  const Eigen::Matrix3d& R_IC = T_IC.linear();
  const Eigen::Matrix3d R_WC = R_WI * R_IC;

  const VerticalComponent N = verticalComponentInW(R_WI, R_IC, Eigen::Vector3d(z.x(), z.y(), 1.0));
  Eigen::Matrix<double, 1, 6> dN = Eigen::Matrix<double, 1, 6>::Zero();
  dN.rightCols<3>() = N.J_theta;
  const Eigen::RowVector2d dN_z(R_WC(2, 0), R_WC(2, 1));

  double D;
  Eigen::Matrix<double, 1, 6> dD = Eigen::Matrix<double, 1, 6>::Zero();
  double dD_r = 0.0;
  if (!range) {
    // D = h − e_zᵀ(p_WIa + R_WIa p_IC): ∂/∂δp = −e_zᵀ, ∂/∂δθ = −(∂ of the lever arm's height).
    D = h - T_WIa.translation().z() - R_WI.row(2).dot(T_IC.translation());
    dD(0, 2) = -1.0;
    dD.rightCols<3>() = -verticalComponentInW(R_WI, Eigen::Matrix3d::Identity(),
                                              T_IC.translation())
                             .J_theta;
  } else {
    const VerticalComponent lrf = verticalComponentInW(R_WI, R_IC, beam.pointAt(*range));
    D = lrf.value;
    dD.rightCols<3>() = lrf.J_theta;
    dD_r = R_WC.row(2).dot(beam.direction_C());
  }
  PlaneDepth out;
  if (D == 0.0) return out;
  out.rho = N.value / D;
  if (!(out.rho > 0.0) || !std::isfinite(out.rho)) return out;
  out.valid = true;
  out.J_pose = dN / D - out.rho * dD / D;
  out.J_z = dN_z / D;
  out.J_range = -out.rho * dD_r / D;
  return out;
}

}  // namespace sirvio

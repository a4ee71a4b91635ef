#include "factors/plane_depth_prior_factor.h"

#include <cassert>
#include <cmath>

#include "factors/plane_inverse_depth.h"
#include "factors/pose_block.h"
#include "factors/pose_manifold.h"

namespace sirvio {

bool planeDepthPriorResidual(const PlaneDepthPrior& prior, const Eigen::Vector3d& feature,
                             const Eigen::Isometry3d& T_WIa, const Eigen::Isometry3d& T_IC,
                             const LrfBeam& beam, double* residual,
                             Eigen::Matrix<double, 1, 6>* J_pose, Eigen::RowVector3d* J_feature) {
  assert(residual != nullptr);
  const Eigen::Matrix3d& R_WI = T_WIa.linear();
  const VerticalComponent N = verticalComponentInW(
      R_WI, T_IC.linear(), Eigen::Vector3d(feature.x(), feature.y(), 1.0));
  VerticalComponent D;
  if (prior.plane == PlaneDepthPrior::Plane::kLrfHit) {
    D = verticalComponentInW(R_WI, T_IC.linear(), beam.pointAt(prior.range));
  } else {
    D.value = prior.depth;  // J_theta stays 0: the plane is held where the prior put it
  }
  if (D.value == 0.0 || !std::isfinite(D.value)) return false;
  const double rho_plane = N.value / D.value;
  *residual = feature.z() - rho_plane;
  if (J_pose) {
    J_pose->setZero();
    J_pose->rightCols<3>() = -(N.J_theta - rho_plane * D.J_theta) / D.value;
  }
  if (J_feature) {
    const Eigen::Matrix3d R_WC = R_WI * T_IC.linear();
    *J_feature << -R_WC(2, 0) / D.value, -R_WC(2, 1) / D.value, 1.0;
  }
  return true;
}

PlaneDepthPriorCostFunction::PlaneDepthPriorCostFunction(const PlaneDepthPrior& prior,
                                                         const Eigen::Isometry3d& T_IC,
                                                         const LrfBeam& beam)
    : prior_(prior), T_IC_(T_IC), beam_(beam) {
  assert(prior.sigma > 0.0);
}

bool PlaneDepthPriorCostFunction::Evaluate(double const* const* parameters, double* residuals,
                                           double** jacobians) const {
  Eigen::Matrix<double, 1, 6> J_pose;
  Eigen::RowVector3d J_feature;
  const bool want = jacobians != nullptr;
  double r;
  if (!planeDepthPriorResidual(prior_, Eigen::Map<const Eigen::Vector3d>(parameters[1]),
                               isometryFromPoseBlock(parameters[0]), T_IC_, beam_, &r,
                               want && jacobians[0] ? &J_pose : nullptr,
                               want && jacobians[1] ? &J_feature : nullptr))
    return false;
  const double inv_sigma = 1.0 / prior_.sigma;
  residuals[0] = inv_sigma * r;
  if (want && jacobians[0])
    Eigen::Map<Eigen::Matrix<double, 1, 7>>{jacobians[0]} =
        inv_sigma * J_pose * poseMinusJacobian(parameters[0]);
  if (want && jacobians[1]) Eigen::Map<Eigen::RowVector3d>{jacobians[1]} = inv_sigma * J_feature;
  return true;
}

}  // namespace sirvio

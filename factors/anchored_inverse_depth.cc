#include "factors/anchored_inverse_depth.h"

#include <cassert>

#include "core/so3.h"
#include "factors/pose_manifold.h"

namespace sirvio {

Eigen::Vector3d InverseDepthFeature::pointInAnchor() const {
  assert(rho != 0.0);
  return bearing() / rho;
}

InverseDepthFeature InverseDepthFeature::fromPointInAnchor(const Eigen::Vector3d& p_Ca) {
  assert(p_Ca.z() > 0.0);
  return {p_Ca.x() / p_Ca.z(), p_Ca.y() / p_Ca.z(), 1.0 / p_Ca.z()};
}

Eigen::Isometry3d cameraPose(const Eigen::Isometry3d& T_WI, const Eigen::Isometry3d& T_IC) {
  return T_WI * T_IC;
}

Eigen::Vector3d featureWorldPoint(const InverseDepthFeature& f, const Eigen::Isometry3d& T_WIa,
                                  const Eigen::Isometry3d& T_IC, Matrix36* J_anchor,
                                  Eigen::Matrix3d* J_feature, Matrix36* J_extrinsic) {
  assert(f.rho != 0.0);
  const Eigen::Matrix3d& R_WIa = T_WIa.linear();
  const Eigen::Matrix3d& R_IC = T_IC.linear();
  const Eigen::Vector3d p_Ca = f.pointInAnchor();
  const Eigen::Vector3d p_Ia = T_IC.translation() + R_IC * p_Ca;
  if (J_anchor) {
    J_anchor->leftCols<3>().setIdentity();
    // R·Exp(δθ)·x ≈ R·x − R·[x]×·δθ.
    J_anchor->rightCols<3>() = -R_WIa * so3::skew(p_Ia);
  }
  if (J_feature || J_extrinsic) {
    const Eigen::Matrix3d R_WCa = R_WIa * R_IC;
    if (J_feature) {
      J_feature->col(0) = R_WCa.col(0) / f.rho;
      J_feature->col(1) = R_WCa.col(1) / f.rho;
      J_feature->col(2) = -R_WCa * p_Ca / f.rho;
    }
    if (J_extrinsic) {
      J_extrinsic->leftCols<3>() = R_WIa;
      J_extrinsic->rightCols<3>() = -R_WCa * so3::skew(p_Ca);
    }
  }
  return T_WIa.translation() + R_WIa * p_Ia;
}

InverseDepthFeature featureFromWorldPoint(const Eigen::Vector3d& p_W,
                                          const Eigen::Isometry3d& T_WIa,
                                          const Eigen::Isometry3d& T_IC) {
  return InverseDepthFeature::fromPointInAnchor(cameraPose(T_WIa, T_IC).inverse() * p_W);
}

}  // namespace sirvio

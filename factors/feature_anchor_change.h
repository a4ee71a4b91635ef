#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "factors/anchored_inverse_depth.h"

// The change of anchor of an inverse-depth feature, shared by both back-ends (the EKF's
// clone window, the smoother's marginalization): the same world point re-expressed in the
// camera of another pose, with the exact Jacobians of the transform:
//   p_W = p_WCa + R_WCa b/ρ            (featureWorldPoint)
//   p_Cb = R_CbW (p_W − p_WCb),  f' = (x/z, y/z, 1/z) of p_Cb,
//   ∂f'/∂p_Cb = [1/z 0 −x/z²; 0 1/z −y/z²; 0 0 −1/z²],
//   ∂p_Cb/∂p_W = R_CbW,  ∂p_Cb/∂δp_b = −R_CbW,  ∂p_Cb/∂δθ_b = R_ICᵀ [p_Ib]×,
// with p_Ib = R_WIbᵀ (p_W − p_WIb); pose perturbations right, tangent [δp δθ].
namespace sirvio {

struct Reanchored {
  bool valid = false;  // false when the point is not in front of the new anchor camera
  InverseDepthFeature f;
  Eigen::Matrix<double, 3, 6> J_old_anchor;
  Eigen::Matrix3d J_feature;
  Eigen::Matrix<double, 3, 6> J_new_anchor;
};

// f anchored at T_WIa → the same point anchored at T_WIb.
Reanchored reanchorFeature(const InverseDepthFeature& f, const Eigen::Isometry3d& T_WIa,
                           const Eigen::Isometry3d& T_WIb, const Eigen::Isometry3d& T_IC);

}  // namespace sirvio

#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "backend_ekf/ekf_state.h"

// The sliding window of clones (docs/ekf.md, "Window"): a clone per accepted image; once
// there are more than n_poses_max, the oldest leaves. Features anchored to it are first
// re-anchored to the newest clone b with the exact Jacobian transform:
//   p_W = p_WCa + R_WCa b/ρ            (featureWorldPoint, factors/)
//   p_Cb = R_CbW (p_W − p_WCb),  f' = (x/z, y/z, 1/z) of p_Cb,
//   ∂f'/∂p_Cb = [1/z 0 −x/z²; 0 1/z −y/z²; 0 0 −1/z²],
//   ∂p_Cb/∂p_W = R_CbW,  ∂p_Cb/∂δp_b = −R_CbW,  ∂p_Cb/∂δθ_b = R_ICᵀ [p_Ib]×,
// with p_Ib = R_WIbᵀ (p_W − p_WIb).
namespace sirvio {

struct Reanchored {
  bool valid = false;  // false when the point is not in front of the new anchor camera
  InverseDepthFeature f;
  Eigen::Matrix<double, 3, 6> J_old_anchor;
  Eigen::Matrix3d J_feature;
  Eigen::Matrix<double, 3, 6> J_new_anchor;
};

Reanchored reanchorFeature(const InverseDepthFeature& f, const Eigen::Isometry3d& T_WIa,
                           const Eigen::Isometry3d& T_WIb, const Eigen::Isometry3d& T_IC);

// Removes clones beyond n_poses_max, oldest first, re-anchoring their features to the newest
// clone; a feature that cannot be re-anchored (behind the newest camera) is dropped. Returns
// the number of features re-anchored.
int trimWindow(EkfState* state, int n_poses_max, const Eigen::Isometry3d& T_IC);

// The clone of the image `images_back` images before the one at t_ns (a range feature's
// creation image, track_length − 1 back): the clone whose stamp is nearest to
// t − images_back / rate_hz, if it lies within half an image period of it; else nullptr.
// By time, not by counting clones, so that images the estimator refused (no clone) or never
// received in between do not shift the anchor.
const CloneBlock* cloneImagesBack(const EkfState& state, int64_t t_ns, int images_back,
                                  double rate_hz);

}  // namespace sirvio

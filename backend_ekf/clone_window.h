#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "backend_ekf/ekf_state.h"
#include "factors/feature_anchor_change.h"  // reanchorFeature

// The sliding window of clones (docs/ekf.md, "Window"): a clone per accepted image; once
// there are more than n_poses_max, the oldest leaves. Features anchored to it are first
// re-anchored to the newest clone b with the exact Jacobian transform of
// factors/feature_anchor_change.h.
namespace sirvio {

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

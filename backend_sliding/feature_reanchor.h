#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

#include "backend_sliding/window_state.h"

// Where a feature goes when its anchor, the window's oldest state, is marginalized
// (docs/sliding_window.md, "Marginalization"): a feature the window still tracks keeps its
// block and moves its anchor to the oldest remaining keyframe that sees it (OpenVINS'
// change_anchors, Basalt's landmarks whose host frame leaves); the marginalizer changes the
// variable with the exact transform of factors/feature_anchor_change.h.
namespace sirvio {

// The new anchor of `f` (anchored at the window's oldest state), or nothing when the newest
// state no longer sees it, no remaining keyframe does, or its point is not in front of that
// keyframe's camera: it is then marginalized and retires.
std::optional<uint64_t> nextAnchor(const WindowState& window, const WindowFeature& f,
                                   const Eigen::Isometry3d& T_IC);

}  // namespace sirvio

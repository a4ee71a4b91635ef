#pragma once

#include <Eigen/Geometry>
#include <optional>

#include "backend_sliding/window_state.h"

// Re-anchoring of a feature whose anchor keyframe leaves the window (VINS-Mono's shift of
// depth to the new start frame): the feature continues anchored at the oldest remaining
// keyframe that saw it, with (α, β, ρ) of its current world point in that camera, so that
// the point itself does not move (docs/sliding_window.md, "Marginalization").
namespace sirvio {

// The feature `f` (anchored at the window's oldest state, still in `window`) re-anchored at
// its next keyframe, or nothing when it is no longer tracked (the newest state does not see
// it), fewer than two remaining keyframes see it (ρ would be unconstrained), or its point is
// not in front of the new anchor camera.
std::optional<WindowFeature> reanchoredFeature(const WindowState& window,
                                               const WindowFeature& f,
                                               const Eigen::Isometry3d& T_IC);

}  // namespace sirvio

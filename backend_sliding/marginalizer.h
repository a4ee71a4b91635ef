#pragma once

#include <vector>

#include "backend_sliding/sliding_options.h"
#include "backend_sliding/window_factors.h"
#include "backend_sliding/window_state.h"

// Marginalization of the oldest window state by Schur complement (docs/sliding_window.md):
// every factor touching its pose and speed-bias, or a feature anchored at it, is linearized
// (at the blocks' first estimates with first_estimate_jacobians) and the state and those
// features are eliminated into the window's new prior (factors/marginalization_prior.h).
// A feature anchored at the state that the window still tracks is not eliminated: its anchor
// moves to its next keyframe (backend_sliding/feature_reanchor.h, keep_tracked_features) by
// an exact change of variable, so its block keeps the information of the factors folded
// into the prior (its observation in the leaving state, its range). The others retire.
namespace sirvio {

struct MarginalizationReport {
  int features = 0;           // features marginalized with the state (retired)
  int moved = 0;              // features kept, anchored at their next keyframe
  int factors = 0;            // factors folded into the prior
  int dropped_factors = 0;    // factors on the newest non-keyframe, dropped instead
  int prior_rank = 0;         // residuals of the new prior
  int prior_tangent_size = 0;
};

// `factors` is the list the last solve used; the window must hold at least two states.
MarginalizationReport marginalizeOldest(WindowState& window, ImuLinks& links,
                                        const std::vector<WindowFactor>& factors,
                                        const SlidingOptions& options,
                                        const Eigen::Isometry3d& T_IC);

}  // namespace sirvio

#pragma once

#include <ceres/problem.h>

#include <vector>

#include "backend_sliding/window_factors.h"
#include "backend_sliding/window_state.h"

// xVIO's χ² gate on the range facet (Delaune, Bayard, Brockers, RA-L 2021; the EKF's,
// docs/ekf.md) in the smoother. A frame's reading is tested once, the first time its facet
// enters a solve: the facet's whitened residual r and tangent Jacobian j at the window's
// current values (the newest state at its IMU prediction, as the EKF tests at its
// propagated state), against Σ, the covariance of the window without the untested facets
// (prior included):
//     accepted  ⇔  r² / (1 + j Σ jᵀ) ≤ χ²₁(p).
// Rough terrain breaks the facet's planarity, and the gate is what keeps the EKF's facet
// from following it; without a gate the smoother's facet had only the Huber loss
// (docs/sliding_window.md, "The problem", facet gate).
namespace sirvio {

struct FacetGateCounts {
  int tested = 0;
  int gated = 0;
  // Left out of this solve untested: the window's information was singular without them.
  int untestable = 0;
};

// `problem` must be WindowFactorBuilder::problem(window, *factors). Tests the facets of
// frames whose gate is kUntested, sets their verdict, and erases from *factors the gated
// and the untestable ones (so the caller rebuilds its problem when the counts say so).
FacetGateCounts gateNewFacets(ceres::Problem& problem, WindowState& window,
                              std::vector<WindowFactor>* factors, double threshold);

}  // namespace sirvio

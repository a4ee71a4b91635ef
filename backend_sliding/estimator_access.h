#pragma once

#include "backend_sliding/sliding_window_estimator.h"
#include "backend_sliding/window_factors.h"
#include "backend_sliding/window_state.h"

// Access to a SlidingWindowEstimator's window for tests and diagnostics, kept out of
// the public header so that it stays small.
namespace sirvio {

struct SlidingWindowAccess {
  static const WindowState& window(const SlidingWindowEstimator& e);
  static const ImuLinks& imuLinks(const SlidingWindowEstimator& e);
  // For tests that inject a fault between two images.
  static WindowState& mutableWindow(SlidingWindowEstimator& e);
};

}  // namespace sirvio

#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "frontend/frontend_options.h"

// When to create a range feature (paper, "Online range-features initialization", the two
// conditions): frame t triggers when
//   (1) score(t) > threshold, and
//   (2) score(t) > score(t + i) for every i = 1..N (N = lookahead),
// and frame t has an LRF reading. Both comparisons are strict, so a tie or a plateau does not
// trigger before its last frame, and a score equal to the threshold does not trigger.
// Condition (2) is known only N frames later, so push() for frame k reports frame k - N.
// Frames within N of the end of the sequence never trigger (their lookahead is incomplete).
// A NaN score (LRF pixel outside the image) never triggers and does not block another frame.
namespace sirvio {

class RangeFeatureSelector {
 public:
  explicit RangeFeatureSelector(const SelectorOptions& options);

  // Adds the next frame's score; `has_range` tells whether the frame has an LRF reading.
  // Returns the index (0-based, in push order) of the frame that triggers now, if any;
  // that index is always size() - 1 - lookahead.
  std::optional<size_t> push(double score, bool has_range);

  size_t size() const { return scores_.size(); }
  const std::vector<double>& scores() const { return scores_; }
  const std::vector<size_t>& triggers() const { return triggers_; }
  const SelectorOptions& options() const { return options_; }

 private:
  SelectorOptions options_;
  std::vector<double> scores_;
  std::vector<bool> has_range_;
  std::vector<size_t> triggers_;
};

}  // namespace sirvio

#include "frontend/range_feature_selector.h"

#include <cmath>

#include "core/error.h"

namespace sirvio {

RangeFeatureSelector::RangeFeatureSelector(const SelectorOptions& options) : options_(options) {
  if (options_.lookahead < 1) throw Error("frontend.selector.lookahead must be at least 1");
}

std::optional<size_t> RangeFeatureSelector::push(double score, bool has_range) {
  scores_.push_back(score);
  has_range_.push_back(has_range);
  const size_t n = static_cast<size_t>(options_.lookahead);
  if (scores_.size() <= n) return std::nullopt;
  const size_t candidate = scores_.size() - 1 - n;
  const double s = scores_[candidate];
  if (!options_.enabled || !has_range_[candidate] || std::isnan(s) || !(s > options_.threshold))
    return std::nullopt;
  for (size_t i = candidate + 1; i < scores_.size(); ++i)
    if (!std::isnan(scores_[i]) && !(s > scores_[i])) return std::nullopt;
  triggers_.push_back(candidate);
  return candidate;
}

}  // namespace sirvio

#include "backend_sliding/marginalizer.h"

#include <algorithm>
#include <map>
#include <set>

#include "core/error.h"

namespace sirvio {

MarginalizationReport marginalizeOldest(WindowState& window, ImuLinks& links,
                                        const std::vector<WindowFactor>& factors,
                                        const SlidingOptions& options) {
  if (window.frames.size() < 2) throw Error("marginalization needs two window states");
  MarginalizationReport report;
  const uint64_t oldest = window.frames.begin()->first;
  const WindowFrame& newest = window.newest();
  const bool drop_newest = !newest.keyframe;

  std::set<BlockRef> marg = {BlockRef::pose(oldest), BlockRef::speedBias(oldest)};
  for (const auto& [track, f] : window.features)
    if (f.anchor == oldest) marg.insert(BlockRef::feature(track));

  auto touches = [](const WindowFactor& f, const std::set<BlockRef>& set) {
    return std::any_of(f.blocks.begin(), f.blocks.end(),
                       [&](const BlockRef& b) { return set.count(b) > 0; });
  };
  const std::set<BlockRef> newest_blocks = {BlockRef::pose(newest.frame),
                                            BlockRef::speedBias(newest.frame)};

  MarginalizationBuilder builder;
  std::map<BlockRef, int> index;
  std::vector<BlockRef> kept;
  std::vector<Eigen::VectorXd> values;  // kept alive: the builder evaluates at these
  for (const WindowFactor& f : factors) {
    if (!touches(f, marg)) continue;
    // The newest frame, when it is no keyframe, leaves the window without a prior: a factor
    // tying it to the prior would keep it alive. Its observations are dropped (VINS-Mono).
    if (drop_newest && touches(f, newest_blocks)) {
      ++report.dropped_factors;
      continue;
    }
    std::vector<int> ids;
    for (const BlockRef& b : f.blocks) {
      auto it = index.find(b);
      if (it == index.end()) {
        values.push_back(window.linearizationValue(b, options.first_estimate_jacobians));
        const bool m = marg.count(b) > 0;
        it = index.emplace(b, builder.addBlock(b.priorBlock(), values.back().data(), m)).first;
        if (!m) kept.push_back(b);
      }
      ids.push_back(it->second);
    }
    builder.addResidual(*f.cost, f.loss.get(), ids);
    ++report.factors;
  }

  auto prior = std::make_shared<MarginalizationPrior>(builder.build(options.marginalization));
  report.prior_rank = prior->numResiduals();
  report.prior_tangent_size = prior->tangentSize();
  if (prior->numResiduals() > 0) {
    for (size_t k = 0; k < kept.size(); ++k)
      window.setLinearizationPoint(kept[k], prior->linearizationPoint()[k]);
    window.prior = WindowPrior{prior, kept};
  } else {
    window.prior.reset();
  }

  for (const BlockRef& b : marg) {
    if (b.kind != BlockRef::Kind::kFeature) continue;
    window.features.erase(b.id);
    window.retired_tracks.insert(b.id);
    ++report.features;
  }
  links.erase(oldest);
  window.frames.erase(oldest);
  return report;
}

}  // namespace sirvio

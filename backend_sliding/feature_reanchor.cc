#include "backend_sliding/feature_reanchor.h"

#include "factors/feature_anchor_change.h"

namespace sirvio {

std::optional<uint64_t> nextAnchor(const WindowState& window, const WindowFeature& f,
                                   const Eigen::Isometry3d& T_IC) {
  if (!window.newest().obs.count(f.track)) return std::nullopt;
  for (auto it = window.frames.upper_bound(f.anchor); it != window.frames.end(); ++it) {
    if (!it->second.keyframe || !it->second.obs.count(f.track)) continue;
    const Reanchored moved =
        reanchorFeature(InverseDepthFeature(f.block),
                        isometryFromPoseBlock(window.frames.at(f.anchor).pose),
                        isometryFromPoseBlock(it->second.pose), T_IC);
    if (!moved.valid) return std::nullopt;
    return it->first;
  }
  return std::nullopt;
}

}  // namespace sirvio

#include "backend_sliding/feature_reanchor.h"

#include <algorithm>

#include "factors/anchored_inverse_depth.h"

namespace sirvio {

std::optional<WindowFeature> reanchoredFeature(const WindowState& window,
                                               const WindowFeature& f,
                                               const Eigen::Isometry3d& T_IC) {
  if (!window.newest().obs.count(f.track)) return std::nullopt;
  const WindowFrame* anchor = nullptr;
  int keyframes_seeing = 0;
  for (auto it = window.frames.upper_bound(f.anchor); it != window.frames.end(); ++it) {
    if (!it->second.keyframe || !it->second.obs.count(f.track)) continue;
    if (!anchor) anchor = &it->second;
    ++keyframes_seeing;
  }
  if (!anchor || keyframes_seeing < 2) return std::nullopt;

  const Eigen::Vector3d p_W =
      featureWorldPoint(InverseDepthFeature(f.block),
                        isometryFromPoseBlock(window.frames.at(f.anchor).pose), T_IC);
  const Eigen::Isometry3d T_WIa = isometryFromPoseBlock(anchor->pose);
  if (!((cameraPose(T_WIa, T_IC).inverse() * p_W).z() > 0.0)) return std::nullopt;
  const Eigen::Vector3d v = featureFromWorldPoint(p_W, T_WIa, T_IC).vector();

  WindowFeature out = f;
  out.anchor = anchor->frame;
  std::copy(v.data(), v.data() + 3, out.block);
  out.reanchored = true;
  out.bearing_from_beam = false;
  out.anchor_uv = anchor->obs.at(f.track);
  return out;
}

}  // namespace sirvio

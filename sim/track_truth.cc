#include "sim/track_truth.h"

#include <algorithm>

#include "core/error.h"

namespace sirvio::sim {
namespace {

constexpr double kMaxRange = 1e7;  // m; beyond any terrain the simulator builds

}  // namespace

TrackTruth::TrackTruth(const TerrainRenderer& renderer, const PinholeCamera& camera)
    : renderer_(renderer), camera_(camera) {}

std::vector<TrackTruth::Error> TrackTruth::observe(const FrameTracks& tracks,
                                                   const std::vector<Eigen::Vector2d>& pixels,
                                                   const Eigen::Isometry3d& T_WC) {
  if (pixels.size() != tracks.obs.size())
    throw sirvio::Error("track truth: " + std::to_string(pixels.size()) + " pixels for " +
                        std::to_string(tracks.obs.size()) + " observations");
  std::vector<Error> errors;
  const Eigen::Isometry3d T_CW = T_WC.inverse();
  for (size_t i = 0; i < tracks.obs.size(); ++i) {
    const Observation& o = tracks.obs[i];
    if (o.is_range_feature) continue;
    if (o.track_length == 1) {
      // The full-detail surface: a world that does not change with the viewer. The image
      // shows relief down to eight footprints only (sim.md), so a point cast through the
      // renderer's band from 12 km would sit metres off the surface seen later from 200 m.
      const Eigen::Vector3d d_W = (T_WC.linear() * camera_.unproject(pixels[i])).normalized();
      if (const auto hit = renderer_.terrain().intersect(T_WC.translation(), d_W, kMaxRange))
        points_W_[o.track_id] = hit->point;
      continue;
    }
    const auto it = points_W_.find(o.track_id);
    if (it == points_W_.end()) continue;  // began before the first image seen, or on the sky
    Eigen::Vector2d uv;
    if (!camera_.project(T_CW * it->second, &uv)) continue;
    const double e = (uv - pixels[i]).norm();
    errors.push_back({tracks.t, o.track_id, o.track_length, e});
    errors_.push_back(e);
    double& worst = worst_[o.track_id];
    worst = std::max(worst, e);
  }
  return errors;
}

TrackTruth::Summary TrackTruth::summary() const {
  Summary s;
  s.tracks = points_W_.size();
  s.observations = errors_.size();
  if (errors_.empty()) return s;
  std::vector<double> e = errors_;
  auto quantile = [&e](double q) {
    const size_t k = static_cast<size_t>(q * (e.size() - 1));
    std::nth_element(e.begin(), e.begin() + k, e.end());
    return e[k];
  };
  s.median = quantile(0.5);
  s.p95 = quantile(0.95);
  s.max = *std::max_element(errors_.begin(), errors_.end());
  for (double x : errors_) s.observations_over_3px += x > 3.0;
  for (const auto& [id, worst] : worst_) s.tracks_over_3px += worst > 3.0;
  return s;
}

}  // namespace sirvio::sim

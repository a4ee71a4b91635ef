#include "sim/sensors/feature_track_simulator.h"

#include <algorithm>
#include <utility>

namespace sirvio::sim {

FeatureTrackSimulator::FeatureTrackSimulator(std::shared_ptr<const Terrain> terrain,
                                             const SensorOptions& sensors,
                                             const FeatureTrackOptions& options, uint64_t seed,
                                             bool noise)
    : terrain_(std::move(terrain)),
      camera_(sensors.camera.camera()),
      T_IC_(sensors.camera.T_IC),
      T_CL_(sensors.lrf.T_CL),
      max_range_(sensors.lrf.max_range),
      options_(options),
      pixel_sigma_(noise ? sensors.camera.pixel_noise_sigma : 0.0),
      point_rng_(deriveSeed(seed, "features.points")),
      pixel_noise_(deriveSeed(seed, "features.pixel_noise")) {}

bool FeatureTrackSimulator::visible(const Eigen::Isometry3d& T_WC, const Eigen::Vector3d& p_W,
                                    Eigen::Vector2d* uv) const {
  const Eigen::Vector3d p_C = T_WC.inverse() * p_W;
  if (p_C.z() <= 0.0 || !camera_.project(p_C, uv) || !camera_.isInImage(*uv, options_.border))
    return false;
  // Occluded when the ray towards the point meets the terrain clearly before it.
  const Eigen::Vector3d origin = T_WC.translation();
  const Eigen::Vector3d to_point = p_W - origin;
  const double distance = to_point.norm();
  const double slack = options_.occlusion_tolerance + 1e-4 * distance;
  return !terrain_->intersect(origin, to_point / distance, distance - slack);
}

Observation FeatureTrackSimulator::observe(const Track& track, const Eigen::Vector2d& uv_true) {
  Eigen::Vector2d uv = uv_true;
  if (pixel_sigma_ > 0.0) {
    uv.x() += pixel_sigma_ * pixel_noise_();
    uv.y() += pixel_sigma_ * pixel_noise_();
  }
  Observation o;
  o.track_id = track.id;
  o.uv = camera_.pixelToNormalized(uv);
  o.is_range_feature = track.is_range_feature;
  o.range = track.range;
  o.track_length = track.length;
  return o;
}

bool FeatureTrackSimulator::farFromOthers(const Eigen::Vector2d& uv,
                                          const std::vector<Eigen::Vector2d>& taken) const {
  const double d2 = options_.min_pixel_distance * options_.min_pixel_distance;
  return std::none_of(taken.begin(), taken.end(),
                      [&](const Eigen::Vector2d& q) { return (q - uv).squaredNorm() < d2; });
}

FrameTracks FeatureTrackSimulator::step(double t, const Eigen::Isometry3d& T_WI,
                                        const std::optional<RangeSample>& range) {
  const Eigen::Isometry3d T_WC = T_WI * T_IC_;
  FrameTracks frame;
  frame.t = t;
  frame.range = range;

  // Keep the tracks that are still visible.
  std::vector<Track> kept;
  std::vector<Eigen::Vector2d> taken;
  int ordinary = 0, ranged = 0;
  for (Track& track : tracks_) {
    Eigen::Vector2d uv;
    if (!visible(T_WC, track.p_W, &uv)) continue;
    ++track.length;
    frame.obs.push_back(observe(track, uv));
    taken.push_back(uv);
    (track.is_range_feature ? ranged : ordinary) += 1;
    kept.push_back(track);
  }
  tracks_ = std::move(kept);

  // A range feature where the beam meets the terrain, at the configured rate, when the LRF
  // read a range at this frame and fewer than max_range_features are alive.
  const bool room = options_.max_range_features == 0 || ranged < options_.max_range_features;
  if (options_.range_feature_rate_hz > 0.0 && range && room &&
      (!next_range_feature_t_ || t >= *next_range_feature_t_ - 1e-9)) {
    const Eigen::Isometry3d T_WL = T_WC * T_CL_;
    const auto hit = terrain_->intersect(T_WL.translation(), T_WL.linear().col(2), max_range_);
    Eigen::Vector2d uv;
    if (hit && visible(T_WC, hit->point, &uv)) {
      Track track{next_id_++, hit->point, 1, true, range->range};
      frame.obs.push_back(observe(track, uv));
      taken.push_back(uv);
      tracks_.push_back(track);
      next_range_feature_t_ = t + 1.0 / options_.range_feature_rate_hz;
    }
  }

  // Replenish: rays through random pixels meet the terrain at new, visible points.
  std::uniform_real_distribution<double> u(options_.border, camera_.width() - 1.0 - options_.border);
  std::uniform_real_distribution<double> v(options_.border, camera_.height() - 1.0 - options_.border);
  const int missing = options_.num_features - ordinary;
  for (int attempt = 0; attempt < 4 * missing && ordinary < options_.num_features; ++attempt) {
    const Eigen::Vector2d px(u(point_rng_), v(point_rng_));
    if (!farFromOthers(px, taken)) continue;
    const Eigen::Vector3d d_W = (T_WC.linear() * camera_.unproject(px)).normalized();
    const double reach = d_W.z() < 0.0
                             ? (T_WC.translation().z() - terrain_->minHeight()) / -d_W.z() + 1.0
                             : 0.0;
    if (reach <= 0.0) continue;
    const auto hit = terrain_->intersect(T_WC.translation(), d_W, reach);
    Eigen::Vector2d uv;
    if (!hit || !visible(T_WC, hit->point, &uv)) continue;
    Track track{next_id_++, hit->point, 1, false, 0.0};
    frame.obs.push_back(observe(track, uv));
    taken.push_back(uv);
    tracks_.push_back(track);
    ++ordinary;
  }
  return frame;
}

}  // namespace sirvio::sim

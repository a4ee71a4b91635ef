#include "sim/sensors/lrf_model.h"

#include <utility>

namespace sirvio::sim {

LrfModel::LrfModel(const LrfOptions& options, const Eigen::Isometry3d& T_IC,
                   std::shared_ptr<const Terrain> terrain, uint64_t seed, bool noise)
    : options_(options),
      T_IL_(T_IC * options.T_CL),
      terrain_(std::move(terrain)),
      noise_source_(deriveSeed(seed, "lrf.range_noise")),
      noise_(noise) {}

std::optional<TerrainHit> LrfModel::beamHit(const Eigen::Isometry3d& T_WI) const {
  const Eigen::Isometry3d T = T_WL(T_WI);
  return terrain_->intersect(T.translation(), T.linear().col(2), options_.max_range);
}

std::optional<double> LrfModel::trueRange(const Eigen::Isometry3d& T_WI) const {
  const auto hit = beamHit(T_WI);
  if (!hit || hit->distance < options_.min_range || hit->distance > options_.max_range)
    return std::nullopt;
  return hit->distance;
}

std::optional<RangeSample> LrfModel::measure(double t, const Eigen::Isometry3d& T_WI) {
  const auto range = trueRange(T_WI);
  if (!range) return std::nullopt;
  RangeSample s;
  s.t = t;
  s.range = *range + (noise_ ? options_.sigma * noise_source_() : 0.0);
  return s;
}

}  // namespace sirvio::sim

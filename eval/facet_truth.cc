#include "eval/facet_truth.h"

#include <utility>

#include "factors/range_facet_factor.h"

namespace sirvio {

namespace {
constexpr double kMaxRay = 1e6;  // m, far beyond any descent's range
}

FacetPlanarityTruth::FacetPlanarityTruth(std::shared_ptr<const sim::Terrain> terrain,
                                         const GroundTruth& truth, const SensorOptions& sensors)
    : terrain_(std::move(terrain)), truth_(truth), T_IC_(sensors.camera.T_IC), beam_(sensors.lrf.T_CL) {}

std::optional<Eigen::Vector3d> FacetPlanarityTruth::hit(const Eigen::Isometry3d& T_WC,
                                                         const Eigen::Vector3d& o_C,
                                                         const Eigen::Vector3d& d_C) const {
  const auto h = terrain_->intersect(T_WC * o_C, (T_WC.linear() * d_C).normalized(), kMaxRay);
  if (!h) return std::nullopt;
  return h->point;
}

void FacetPlanarityTruth::observe(const FrameTracks& frame) {
  if (!truth_.covers(frame.t)) return;
  const Eigen::Isometry3d T_WC = truth_.pose(frame.t) * T_IC_;
  for (const Observation& o : frame.obs) {
    if (o.track_length != 1 || points_W_.count(o.track_id)) continue;
    if (auto p = hit(T_WC, Eigen::Vector3d::Zero(), Eigen::Vector3d(o.uv.x(), o.uv.y(), 1.0)))
      points_W_[o.track_id] = *p;
  }
}

std::optional<Eigen::Vector3d> FacetPlanarityTruth::point(uint64_t track_id) const {
  const auto it = points_W_.find(track_id);
  if (it == points_W_.end()) return std::nullopt;
  return it->second;
}

std::optional<double> FacetPlanarityTruth::planarityError(
    double t, const std::array<uint64_t, 3>& track_ids) const {
  std::array<Eigen::Vector3d, 3> P_W;
  for (int i = 0; i < 3; ++i) {
    const auto it = points_W_.find(track_ids[i]);
    if (it == points_W_.end()) return std::nullopt;
    P_W[i] = it->second;
  }
  if (!truth_.covers(t)) return std::nullopt;
  const Eigen::Isometry3d T_WC = truth_.pose(t) * T_IC_;
  const Eigen::Vector3d o_W = T_WC * beam_.origin_C();
  const Eigen::Vector3d d_W = (T_WC.linear() * beam_.direction_C()).normalized();
  const auto h = terrain_->intersect(o_W, d_W, kMaxRay);
  if (!h) return std::nullopt;
  return facetPlanarityError(h->distance, o_W, d_W, P_W);
}

}  // namespace sirvio

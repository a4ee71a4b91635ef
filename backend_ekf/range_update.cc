#include "backend_ekf/range_update.h"

#include <opencv2/imgproc.hpp>

#include "factors/range_facet_factor.h"

namespace sirvio {

bool facetContaining(const std::vector<Observation>& obs, const PinholeCamera& camera,
                     const Eigen::Vector2d& pixel, std::array<uint64_t, 3>* track_ids) {
  if (obs.size() < 3) return false;
  // Points may project slightly outside the image; the rectangle must hold all of them.
  std::vector<cv::Point2f> pts;
  float x0 = 0.f, y0 = 0.f, x1 = camera.width(), y1 = camera.height();
  for (const Observation& o : obs) {
    const Eigen::Vector2d uv = camera.normalizedToPixel(o.uv);
    pts.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
    x0 = std::min(x0, pts.back().x), y0 = std::min(y0, pts.back().y);
    x1 = std::max(x1, pts.back().x), y1 = std::max(y1, pts.back().y);
  }
  cv::Subdiv2D subdiv(cv::Rect(static_cast<int>(x0) - 1, static_cast<int>(y0) - 1,
                               static_cast<int>(x1 - x0) + 3, static_cast<int>(y1 - y0) + 3));
  std::vector<int> vertex_to_obs;  // Subdiv2D vertex id → obs index; ids 0..3 are virtual
  for (size_t i = 0; i < pts.size(); ++i) {
    const int v = subdiv.insert(pts[i]);
    if (v >= static_cast<int>(vertex_to_obs.size())) vertex_to_obs.resize(v + 1, -1);
    if (vertex_to_obs[v] < 0) vertex_to_obs[v] = static_cast<int>(i);
  }
  int edge = 0, vertex = 0;
  const int loc =
      subdiv.locate(cv::Point2f(static_cast<float>(pixel.x()), static_cast<float>(pixel.y())),
                    edge, vertex);
  if (loc != cv::Subdiv2D::PTLOC_INSIDE && loc != cv::Subdiv2D::PTLOC_ON_EDGE) return false;
  const int e1 = subdiv.getEdge(edge, cv::Subdiv2D::NEXT_AROUND_LEFT);
  const std::array<int, 3> v = {subdiv.edgeOrg(edge), subdiv.edgeDst(edge), subdiv.edgeDst(e1)};
  for (int k = 0; k < 3; ++k) {
    if (v[k] < 4 || v[k] >= static_cast<int>(vertex_to_obs.size()) || vertex_to_obs[v[k]] < 0)
      return false;  // a virtual outer vertex
    (*track_ids)[k] = obs[vertex_to_obs[v[k]]].track_id;
  }
  return (*track_ids)[0] != (*track_ids)[1] && (*track_ids)[1] != (*track_ids)[2] &&
         (*track_ids)[0] != (*track_ids)[2];
}

namespace {

// Whitened 1×dim() row of the facet (H = −∂r/∂x / σ, r / σ).
bool facetRow(const EkfState& at, const std::array<uint64_t, 3>& ids, int64_t observer_ns,
              double range, double sigma_range, const Eigen::Isometry3d& T_IC,
              const LrfBeam& beam, Eigen::MatrixXd* H, Eigen::VectorXd* r,
              double* predicted = nullptr) {
  const CloneBlock* obs = at.clone(observer_ns);
  if (!obs) return false;
  std::array<FacetVertex, 3> vertices;
  std::array<const FeatureBlock*, 3> fb{};
  std::array<const CloneBlock*, 3> anchors{};
  for (int k = 0; k < 3; ++k) {
    fb[k] = at.feature(ids[k]);
    if (!fb[k]) return false;
    anchors[k] = at.clone(fb[k]->anchor_ns);
    vertices[k] = FacetVertex{anchors[k]->T_WI, fb[k]->f};
  }
  double res = 0.0;
  RangeFacetJacobians J;
  FacetHit hit;
  if (rangeFacetResidual(range, obs->T_WI, vertices, T_IC, beam, &res, &J, &hit) !=
      FacetStatus::kValid)
    return false;
  H->setZero(1, at.dim());
  H->block<1, 6>(0, obs->index) += J.observer;
  for (int k = 0; k < 3; ++k) {
    H->block<1, 6>(0, anchors[k]->index) += J.anchor[k];
    H->block<1, 3>(0, fb[k]->index) += J.feature[k];
  }
  *H = -*H / sigma_range;
  r->resize(1);
  (*r)[0] = res / sigma_range;
  if (predicted) *predicted = hit.range;
  return true;
}

}  // namespace

FacetUpdateResult rangeFacetUpdate(EkfState* state, const std::vector<Observation>& obs,
                                   int64_t observer_ns, double range, double sigma_range,
                                   const PinholeCamera& camera, const Eigen::Isometry3d& T_IC,
                                   const LrfBeam& beam, double gate_chi2, int iekf_iter) {
  FacetUpdateResult result;
  std::vector<Observation> slam_obs;
  for (const Observation& o : obs)
    if (state->feature(o.track_id)) slam_obs.push_back(o);
  const std::optional<Eigen::Vector2d> pixel = beam.pixel(camera, range);
  if (!pixel || !facetContaining(slam_obs, camera, *pixel, &result.track_ids)) return result;
  Eigen::MatrixXd H;
  Eigen::VectorXd r;
  if (!facetRow(*state, result.track_ids, observer_ns, range, sigma_range, T_IC, beam, &H, &r,
                &result.predicted_range)) {
    result.outcome = FacetUpdateResult::Outcome::kInvalidFacet;
    return result;
  }
  const double S = (H * state->covariance() * H.transpose())(0, 0) + 1.0;
  if (!(r[0] * r[0] / S <= gate_chi2)) {
    result.outcome = FacetUpdateResult::Outcome::kGated;
    return result;
  }
  const EkfState::Model model = [&](const EkfState& at, Eigen::MatrixXd* Hm,
                                    Eigen::VectorXd* rm) {
    return facetRow(at, result.track_ids, observer_ns, range, sigma_range, T_IC, beam, Hm, rm);
  };
  result.outcome = state->update(model, iekf_iter) ? FacetUpdateResult::Outcome::kAccepted
                                                   : FacetUpdateResult::Outcome::kInvalidFacet;
  return result;
}

}  // namespace sirvio

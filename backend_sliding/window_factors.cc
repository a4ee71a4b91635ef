#include "backend_sliding/window_factors.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <optional>

#include "factors/first_estimate_cost.h"
#include "factors/imu_factor.h"
#include "factors/marginalization_prior.h"
#include "factors/plane_depth_prior_factor.h"
#include "factors/pose_manifold.h"
#include "factors/range_facet_factor.h"
#include "factors/range_feature_factor.h"
#include "factors/reprojection_factor.h"

namespace sirvio {

namespace {

// ceres::Problem takes no ownership of shared pieces: they outlive it in the factor list.
ceres::Problem::Options nonOwningProblemOptions() {
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return o;
}

// Whether p lies in the triangle abc (either winding), edges included.
bool insideTriangle(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                    const Eigen::Vector2d& c) {
  auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return u.x() * v.y() - u.y() * v.x();
  };
  const double d0 = cross(b - a, p - a), d1 = cross(c - b, p - b), d2 = cross(a - c, p - c);
  return (d0 >= 0 && d1 >= 0 && d2 >= 0) || (d0 <= 0 && d1 <= 0 && d2 <= 0);
}

const char* typeName(WindowFactor::Type type) {
  switch (type) {
    case WindowFactor::Type::kPrior: return "marginalization prior";
    case WindowFactor::Type::kImu: return "IMU";
    case WindowFactor::Type::kReprojection: return "reprojection";
    case WindowFactor::Type::kAnchor: return "anchor observation";
    case WindowFactor::Type::kRangeFeature: return "range feature";
    case WindowFactor::Type::kRangeFacet: return "range facet";
    case WindowFactor::Type::kDepthPrior: return "depth prior";
  }
  return "factor";
}

}  // namespace

const WindowFactor* firstInvalidFactor(WindowState& window,
                                       const std::vector<WindowFactor>& factors) {
  for (const WindowFactor& f : factors) {
    std::vector<const double*> params;
    for (const BlockRef& b : f.blocks) params.push_back(window.block(b));
    Eigen::VectorXd r(f.cost->num_residuals());
    if (!f.cost->Evaluate(params.data(), r.data(), nullptr) || !r.allFinite()) return &f;
  }
  return nullptr;
}

std::string describeFactor(const WindowFactor& factor) {
  std::string out = std::string(typeName(factor.type)) + " (";
  for (size_t k = 0; k < factor.blocks.size(); ++k) {
    const BlockRef& b = factor.blocks[k];
    out += k ? ", " : "";
    out += b.kind == BlockRef::Kind::kFeature ? "track "
           : b.kind == BlockRef::Kind::kPose  ? "pose "
                                              : "speed-bias ";
    out += std::to_string(b.id);
  }
  return out + ")";
}

WindowFactorBuilder::WindowFactorBuilder(const SlidingOptions& options,
                                         const SensorOptions& sensors)
    : options_(options),
      sensors_(sensors),
      camera_(sensors.camera.camera()),
      beam_(sensors.lrf.T_CL),
      sigma_uv_(normalizedSigma(sensors.camera.pixel_noise_sigma, camera_.fx())),
      pose_manifold_(std::make_shared<PoseManifold>()) {
  if (options.robust_loss == "cauchy")
    loss_ = std::make_shared<ceres::CauchyLoss>(options.robust_loss_scale);
  else
    loss_ = std::make_shared<ceres::HuberLoss>(options.robust_loss_scale);
}

std::vector<WindowFactor> WindowFactorBuilder::build(WindowState& window, const ImuLinks& links,
                                                     FactorCounts* counts) const {
  std::vector<WindowFactor> out;
  *counts = {};
  if (window.prior) {
    out.push_back({WindowFactor::Type::kPrior,
                   std::make_shared<MarginalizationPriorCost>(window.prior->prior), nullptr,
                   window.prior->blocks});
  }
  for (auto it = window.frames.begin(); std::next(it) != window.frames.end(); ++it) {
    const uint64_t i = it->first, j = std::next(it)->first;
    out.push_back({WindowFactor::Type::kImu, std::make_shared<ImuCostFunction>(links.at(i)),
                   nullptr,
                   {BlockRef::pose(i), BlockRef::speedBias(i), BlockRef::pose(j),
                    BlockRef::speedBias(j)}});
    ++counts->imu;
  }
  for (const auto& [track, f] : window.features) addFeatureFactors(window, f, &out, counts);
  if (options_.lrf_mode == "facet") addFacetFactors(window, &out, counts);
  if (options_.first_estimate_window)
    for (WindowFactor& f : out) {
      if (f.type == WindowFactor::Type::kPrior) continue;
      std::vector<std::optional<Eigen::VectorXd>> x_lin;
      for (const BlockRef& b : f.blocks) x_lin.push_back(window.firstEstimate(b));
      if (std::any_of(x_lin.begin(), x_lin.end(), [](const auto& x) { return x.has_value(); }))
        f.cost = std::make_shared<FirstEstimateCost>(f.cost, std::move(x_lin));
    }
  return out;
}

void WindowFactorBuilder::addFeatureFactors(WindowState& window, const WindowFeature& f,
                                            std::vector<WindowFactor>* out,
                                            FactorCounts* counts) const {
  const BlockRef feature = BlockRef::feature(f.track);
  // The anchor's own observation constrains (α, β); for a range feature created at an image
  // that did not report it, the LRF beam's bearing stands in for it.
  out->push_back({WindowFactor::Type::kAnchor,
                  std::make_shared<AnchorReprojectionCostFunction>(f.anchor_uv, sigma_uv_),
                  f.bearing_from_beam ? nullptr : loss_, {feature}});
  for (auto it = window.frames.upper_bound(f.anchor); it != window.frames.end(); ++it) {
    const auto obs = it->second.obs.find(f.track);
    if (obs == it->second.obs.end()) continue;
    out->push_back({WindowFactor::Type::kReprojection,
                    std::make_shared<ReprojectionCostFunction>(obs->second, sigma_uv_,
                                                               sensors_.camera.T_IC),
                    loss_, {BlockRef::pose(f.anchor), BlockRef::pose(it->first), feature}});
    ++counts->reprojection;
  }
  if (f.first_anchor_factors_in_prior) return;
  if (f.depth_prior) {
    out->push_back({WindowFactor::Type::kDepthPrior,
                    std::make_shared<PlaneDepthPriorCostFunction>(*f.depth_prior,
                                                                  sensors_.camera.T_IC, beam_),
                    nullptr, {BlockRef::pose(f.anchor), feature}});
    ++counts->depth_prior;
  }
  if (f.is_range_feature && options_.lrf_mode == "range_feature") {
    out->push_back({WindowFactor::Type::kRangeFeature,
                    std::make_shared<RangeFeatureCostFunction>(f.range, sensors_.lrf.sigma, beam_),
                    nullptr, {feature}});
    ++counts->range_feature;
  }
}

// xVIO's range facet: at each window state with an LRF reading, the Delaunay triangle of the
// features' current projections that contains the LRF pixel (none of Subdiv2D's virtual
// outer vertices) gives one range residual.
void WindowFactorBuilder::addFacetFactors(WindowState& window, std::vector<WindowFactor>* out,
                                          FactorCounts* counts) const {
  for (auto& [frame, state] : window.frames) {
    if (!state.range || state.facet_in_prior) continue;
    if (state.facet_gate == WindowFrame::FacetGate::kGated) continue;
    const auto lrf_px = beam_.pixel(camera_, *state.range);
    if (!lrf_px) continue;
    const Eigen::Isometry3d T_WC =
        isometryFromPoseBlock(state.pose) * sensors_.camera.T_IC;
    cv::Subdiv2D subdiv(cv::Rect(-camera_.width(), -camera_.height(), 3 * camera_.width(),
                                 3 * camera_.height()));
    std::vector<uint64_t> vertex_track;  // Subdiv2D vertex id − 4 → track
    std::vector<Eigen::Vector2d> vertex_uv;
    for (const auto& [track, f] : window.features) {
      if (f.anchor > frame) continue;  // the facet uses features already in place
      const Eigen::Vector3d p_W = featureWorldPoint(
          InverseDepthFeature(f.block), isometryFromPoseBlock(window.frames.at(f.anchor).pose),
          sensors_.camera.T_IC);
      Eigen::Vector2d uv;
      if (!camera_.project(T_WC.inverse() * p_W, &uv)) continue;
      if (uv.x() < 0 || uv.y() < 0 || uv.x() >= camera_.width() || uv.y() >= camera_.height())
        continue;
      subdiv.insert(cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y())));
      vertex_track.push_back(track);
      vertex_uv.push_back(uv);
    }
    if (vertex_track.size() < 3) continue;
    int edge = 0, vertex = 0;
    const int where = subdiv.locate(
        cv::Point2f(static_cast<float>(lrf_px->x()), static_cast<float>(lrf_px->y())), edge,
        vertex);
    if (where != cv::Subdiv2D::PTLOC_INSIDE && where != cv::Subdiv2D::PTLOC_ON_EDGE) continue;
    std::array<int, 3> v{};
    int e = edge;
    bool valid = true;
    for (int k = 0; k < 3; ++k) {
      v[k] = subdiv.edgeOrg(e);
      if (v[k] < 4) valid = false;  // Subdiv2D's first vertices are its virtual outer ones
      e = subdiv.getEdge(e, cv::Subdiv2D::NEXT_AROUND_LEFT);
    }
    if (valid) valid = e == edge && insideTriangle(*lrf_px, vertex_uv[v[0] - 4],
                                                   vertex_uv[v[1] - 4], vertex_uv[v[2] - 4]);
    if (!valid) {
      ++counts->facets_refused;
      continue;
    }
    std::array<PoseId, 3> anchors;
    std::array<uint64_t, 3> tracks;
    for (int k = 0; k < 3; ++k) {
      tracks[k] = vertex_track[v[k] - 4];
      anchors[k] = PoseId{window.features.at(tracks[k]).anchor};
    }
    const RangeFacetBlocks blocks = rangeFacetBlocks(PoseId{frame}, anchors);
    auto cost = std::make_shared<RangeFacetCostFunction>(
        *state.range, sensors_.lrf.sigma, sensors_.camera.T_IC, beam_, blocks);
    std::vector<BlockRef> refs;
    for (const PoseId& p : blocks.poses) refs.push_back(BlockRef::pose(p.frame));
    for (uint64_t t : tracks) refs.push_back(BlockRef::feature(t));
    // The facet must be valid where it is added, or Ceres refuses the initial point.
    std::vector<const double*> params;
    for (const BlockRef& b : refs) params.push_back(window.block(b));
    double r = 0.0;
    if (!cost->Evaluate(params.data(), &r, nullptr)) {
      ++counts->facets_refused;
      continue;
    }
    out->push_back({WindowFactor::Type::kRangeFacet, cost, loss_, refs});
    ++counts->range_facet;
  }
}

std::unique_ptr<ceres::Problem> WindowFactorBuilder::problem(
    WindowState& window, const std::vector<WindowFactor>& factors) const {
  auto problem = std::make_unique<ceres::Problem>(nonOwningProblemOptions());
  for (auto& [frame, state] : window.frames) {
    problem->AddParameterBlock(state.pose, 7, pose_manifold_.get());
    problem->AddParameterBlock(state.speed_bias, 9);
  }
  for (auto& [track, f] : window.features) problem->AddParameterBlock(f.block, 3);
  for (const WindowFactor& factor : factors) {
    std::vector<double*> params;
    for (const BlockRef& b : factor.blocks) params.push_back(window.block(b));
    problem->AddResidualBlock(factor.cost.get(), factor.loss.get(), params);
  }
  return problem;
}

}  // namespace sirvio

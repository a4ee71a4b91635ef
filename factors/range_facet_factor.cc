#include "factors/range_facet_factor.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "core/so3.h"
#include "factors/pose_manifold.h"

namespace sirvio {

const char* toString(FacetStatus status) {
  switch (status) {
    case FacetStatus::kValid: return "valid";
    case FacetStatus::kFeatureBehindAnchor: return "feature behind its anchor";
    case FacetStatus::kDegenerateTriangle: return "degenerate triangle";
    case FacetStatus::kGrazing: return "grazing beam";
    case FacetStatus::kBehindBeam: return "plane behind the beam";
  }
  return "unknown";
}

FacetHit intersectBeamWithPlane(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                const std::array<Eigen::Vector3d, 3>& P,
                                const RangeFacetOptions& options) {
  FacetHit hit;
  const Eigen::Vector3d e1 = P[1] - P[0];
  const Eigen::Vector3d e2 = P[2] - P[0];
  const Eigen::Vector3d n = e1.cross(e2);
  const double n_norm = n.norm();
  const double longest2 =
      std::max({e1.squaredNorm(), e2.squaredNorm(), (P[2] - P[1]).squaredNorm()});
  hit.shape = longest2 > 0.0 ? n_norm / longest2 : 0.0;
  if (!(hit.shape >= options.min_triangle_shape)) {
    hit.status = FacetStatus::kDegenerateTriangle;
    return hit;
  }
  hit.normal = n / n_norm;
  const double nd = hit.normal.dot(d);
  hit.beam_plane_sine = std::abs(nd);
  hit.range = hit.normal.dot(P[0] - o) / nd;
  hit.point = o + hit.range * d;
  // (X − P1) = λ2 e1 + λ3 e2, so (X − P1)×e2 = λ2 n and e1×(X − P1) = λ3 n.
  const Eigen::Vector3d w = hit.point - P[0];
  const double inv_n2 = 1.0 / (n_norm * n_norm);
  const double l2 = w.cross(e2).dot(n) * inv_n2;
  const double l3 = e1.cross(w).dot(n) * inv_n2;
  hit.barycentric = Eigen::Vector3d(1.0 - l2 - l3, l2, l3);
  if (hit.beam_plane_sine < options.min_beam_plane_sine) {
    hit.status = FacetStatus::kGrazing;
  } else if (!(hit.range > 0.0)) {
    hit.status = FacetStatus::kBehindBeam;
  } else {
    hit.status = FacetStatus::kValid;
  }
  return hit;
}

FacetStatus rangeFacetResidual(double range_meas, const Eigen::Isometry3d& T_WIk,
                               const std::array<FacetVertex, 3>& vertices,
                               const Eigen::Isometry3d& T_IC, const LrfBeam& beam,
                               double* residual, RangeFacetJacobians* J, FacetHit* hit_out,
                               const RangeFacetOptions& options) {
  assert(residual != nullptr);
  for (const FacetVertex& v : vertices) {
    if (!(v.feature.rho > 0.0)) {
      if (hit_out) *hit_out = FacetHit{FacetStatus::kFeatureBehindAnchor};
      return FacetStatus::kFeatureBehindAnchor;
    }
  }
  std::array<Eigen::Vector3d, 3> P;
  std::array<Matrix36, 3> J_P_anchor;
  std::array<Eigen::Matrix3d, 3> J_P_feature;
  for (int i = 0; i < 3; ++i) {
    P[i] = featureWorldPoint(vertices[i].feature, vertices[i].T_WIa, T_IC,
                             J ? &J_P_anchor[i] : nullptr, J ? &J_P_feature[i] : nullptr);
  }
  const Eigen::Matrix3d& R_WIk = T_WIk.linear();
  const Eigen::Vector3d o_I = T_IC * beam.origin_C();
  const Eigen::Vector3d d_I = T_IC.linear() * beam.direction_C();
  const Eigen::Vector3d o_W = T_WIk * o_I;
  const Eigen::Vector3d d_W = R_WIk * d_I;

  const FacetHit hit = intersectBeamWithPlane(o_W, d_W, P, options);
  if (hit_out) *hit_out = hit;
  if (hit.status != FacetStatus::kValid) return hit.status;
  *residual = range_meas - hit.range;
  if (!J) return hit.status;

  // ∂r/∂X-direction: r = r_meas − t, and every input moves t through n̂ᵀ(·)/n̂ᵀd.
  const Eigen::RowVector3d g = hit.normal.transpose() / hit.normal.dot(d_W);
  // Observing pose: o_W = p_WIk + R_WIk o_I, d_W = R_WIk d_I, so dt = −g (do + t dd) and
  // R Exp(δθ) x ≈ R x − R [x]× δθ gives dt/dδθ = g R_WIk [o_I + t d_I]×.
  const Eigen::Vector3d X_I = o_I + hit.range * d_I;
  J->observer.leftCols<3>() = g;
  J->observer.rightCols<3>() = -g * R_WIk * so3::skew(X_I);
  for (int i = 0; i < 3; ++i) {
    const Eigen::RowVector3d J_r_P = -hit.barycentric[i] * g;
    J->anchor[i] = J_r_P * J_P_anchor[i];
    J->feature[i] = J_r_P * J_P_feature[i];
  }
  return hit.status;
}

std::optional<double> facetPlanarityError(double true_range, const Eigen::Vector3d& o_W,
                                          const Eigen::Vector3d& d_W,
                                          const std::array<Eigen::Vector3d, 3>& P_W,
                                          const RangeFacetOptions& options) {
  const FacetHit hit = intersectBeamWithPlane(o_W, d_W.normalized(), P_W, options);
  if (hit.status != FacetStatus::kValid) return std::nullopt;
  return true_range - hit.range;
}

RangeFacetBlocks rangeFacetBlocks(PoseId observer, const std::array<PoseId, 3>& anchors) {
  RangeFacetBlocks blocks;
  blocks.poses.push_back(observer);
  for (int i = 0; i < 3; ++i) {
    const auto it = std::find(blocks.poses.begin(), blocks.poses.end(), anchors[i]);
    blocks.anchor_block[i] = static_cast<int>(it - blocks.poses.begin());
    if (it == blocks.poses.end()) blocks.poses.push_back(anchors[i]);
  }
  return blocks;
}

RangeFacetCostFunction::RangeFacetCostFunction(double range_meas, double sigma,
                                               const Eigen::Isometry3d& T_IC,
                                               const LrfBeam& beam,
                                               const RangeFacetBlocks& blocks,
                                               const RangeFacetOptions& options)
    : range_meas_(range_meas),
      inv_sigma_(1.0 / sigma),
      T_IC_(T_IC),
      beam_(beam),
      anchor_block_(blocks.anchor_block),
      num_poses_(static_cast<int>(blocks.poses.size())),
      options_(options) {
  assert(sigma > 0.0);
  assert(num_poses_ >= 1 && num_poses_ <= 4);
  for ([[maybe_unused]] int b : anchor_block_) assert(b >= 0 && b < num_poses_);
  set_num_residuals(1);
  std::vector<int32_t>* sizes = mutable_parameter_block_sizes();
  sizes->assign(num_poses_, kPoseAmbientSize);
  sizes->insert(sizes->end(), 3, 3);
}

bool RangeFacetCostFunction::Evaluate(double const* const* parameters, double* residuals,
                                      double** jacobians) const {
  std::array<Eigen::Isometry3d, 4> T_WI;
  for (int b = 0; b < num_poses_; ++b) T_WI[b] = isometryFromPoseBlock(parameters[b]);
  std::array<FacetVertex, 3> vertices;
  for (int i = 0; i < 3; ++i) {
    vertices[i].T_WIa = T_WI[anchor_block_[i]];
    vertices[i].feature = InverseDepthFeature(parameters[num_poses_ + i]);
  }
  RangeFacetJacobians J;
  double r;
  if (rangeFacetResidual(range_meas_, T_WI[0], vertices, T_IC_, beam_, &r,
                         jacobians ? &J : nullptr, nullptr, options_) != FacetStatus::kValid) {
    return false;
  }
  residuals[0] = inv_sigma_ * r;
  if (!jacobians) return true;
  // Tangent Jacobian of each pose block: the observer's plus every anchor that uses it.
  std::array<Eigen::Matrix<double, 1, 6>, 4> J_pose;
  for (int b = 0; b < num_poses_; ++b) J_pose[b].setZero();
  J_pose[0] = J.observer;
  for (int i = 0; i < 3; ++i) J_pose[anchor_block_[i]] += J.anchor[i];
  for (int b = 0; b < num_poses_; ++b) {
    if (!jacobians[b]) continue;
    Eigen::Map<Eigen::Matrix<double, 1, 7>>{jacobians[b]} =
        inv_sigma_ * J_pose[b] * poseMinusJacobian(parameters[b]);
  }
  for (int i = 0; i < 3; ++i) {
    if (!jacobians[num_poses_ + i]) continue;
    Eigen::Map<Eigen::RowVector3d>{jacobians[num_poses_ + i]} = inv_sigma_ * J.feature[i];
  }
  return true;
}

}  // namespace sirvio

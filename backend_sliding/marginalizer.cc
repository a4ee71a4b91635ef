#include "backend_sliding/marginalizer.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <ceres/crs_matrix.h>
#include <ceres/problem.h>

#include <Eigen/QR>

#include "backend_sliding/feature_reanchor.h"
#include "core/error.h"
#include "factors/feature_anchor_change.h"
#include "factors/pose_manifold.h"

namespace sirvio {

MarginalizationReport marginalizeOldest(WindowState& window, ImuLinks& links,
                                        const std::vector<WindowFactor>& factors,
                                        const SlidingOptions& options,
                                        const Eigen::Isometry3d& T_IC) {
  if (window.frames.size() < 2) throw Error("marginalization needs two window states");
  MarginalizationReport report;
  const uint64_t oldest = window.frames.begin()->first;
  const WindowFrame& newest = window.newest();
  const bool drop_newest = !newest.keyframe;
  // Linearization values: first estimates, or the current estimate where anchors move.
  const bool fej = options.firstEstimateJacobians();

  // Features anchored at x_0 that the window still tracks stay, anchored at their next
  // keyframe (the change of variable below); the others are eliminated with x_0.
  std::set<BlockRef> marg = {BlockRef::pose(oldest), BlockRef::speedBias(oldest)};
  std::map<uint64_t, uint64_t> moved;  // track → new anchor
  for (const auto& [track, f] : window.features) {
    if (f.anchor != oldest) continue;
    auto anchor =
        options.keepsTrackedFeatures() ? nextAnchor(window, f, T_IC) : std::nullopt;
    // The change of variable is also taken at the linearization point: it must exist there.
    if (anchor &&
        !reanchorFeature(
             InverseDepthFeature(window.linearizationValue(BlockRef::feature(track), fej).data()),
             isometryFromPoseBlock(window.linearizationValue(BlockRef::pose(oldest), fej).data()),
             isometryFromPoseBlock(window.linearizationValue(BlockRef::pose(*anchor), fej).data()),
             T_IC)
             .valid)
      anchor.reset();
    if (anchor)
      moved.emplace(track, *anchor);
    else
      marg.insert(BlockRef::feature(track));
  }

  auto touches = [](const WindowFactor& f, const std::set<BlockRef>& set) {
    return std::any_of(f.blocks.begin(), f.blocks.end(),
                       [&](const BlockRef& b) { return set.count(b) > 0; });
  };
  auto touchesMoved = [&](const WindowFactor& f) {
    return std::any_of(f.blocks.begin(), f.blocks.end(), [&](const BlockRef& b) {
      return b.kind == BlockRef::Kind::kFeature && moved.count(b.id) > 0;
    });
  };
  // Whether a factor touches x_0 or an eliminated feature once the moved features are
  // anchored at their new keyframes: a moved feature's reprojection into a later state
  // then no longer does (it stays in the window, re-expressed by the builder), while its
  // observation in x_0, its range factor and any prior on it do (they read x_0's camera).
  auto foldedIn = [&](const WindowFactor& f) {
    // The window has one prior: the new one replaces it, so it always goes in (a part of it
    // that does not touch x_0 passes through the elimination unchanged).
    if (f.type == WindowFactor::Type::kPrior) return true;
    if (!touchesMoved(f)) return touches(f, marg);
    std::set<BlockRef> others = marg;
    others.erase(BlockRef::pose(oldest));
    switch (f.type) {
      case WindowFactor::Type::kReprojection: return touches(f, others);
      case WindowFactor::Type::kRangeFacet:  // its own state first (rangeFacetBlocks)
        return f.blocks.front() == BlockRef::pose(oldest) || touches(f, others);
      default: return true;
    }
  };
  const std::set<BlockRef> newest_blocks = {BlockRef::pose(newest.frame),
                                            BlockRef::speedBias(newest.frame)};

  // The factors to fold in, and their blocks at the linearization values.
  std::vector<const WindowFactor*> selected;
  if (window.prior && std::none_of(factors.begin(), factors.end(), [](const WindowFactor& f) {
        return f.type == WindowFactor::Type::kPrior;
      }))
    throw Error("marginalization: the factor list lacks the window's prior");
  for (const WindowFactor& f : factors) {
    if (!foldedIn(f)) continue;
    // The newest frame, when it is no keyframe, leaves the window without a prior: a factor
    // tying it to the prior would keep it alive. Its observations are dropped (VINS-Mono).
    if (drop_newest && touches(f, newest_blocks)) {
      ++report.dropped_factors;
      continue;
    }
    selected.push_back(&f);
  }
  std::map<BlockRef, Eigen::VectorXd> values;
  for (const WindowFactor* f : selected)
    for (const BlockRef& b : f->blocks)
      if (!values.count(b))
        values.emplace(b, window.linearizationValue(b, fej));
  for (const auto& [track, anchor] : moved) {
    const BlockRef f = BlockRef::feature(track), a = BlockRef::pose(anchor);
    if (!values.count(f)) continue;  // no factor of it is folded in: nothing to change
    if (!values.count(a))
      values.emplace(a, window.linearizationValue(a, fej));
    if (!values.count(BlockRef::pose(oldest)))
      values.emplace(BlockRef::pose(oldest),
                     window.linearizationValue(BlockRef::pose(oldest), fej));
  }

  // A throw-away problem over copies of those values: Ceres' own evaluator gives the
  // whitened, robustified (Triggs-corrected) residuals and tangent-space Jacobians.
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  PoseManifold pose_manifold;
  ceres::Problem problem(po);
  for (auto& [b, v] : values)
    problem.AddParameterBlock(v.data(), static_cast<int>(v.size()),
                              b.kind == BlockRef::Kind::kPose ? &pose_manifold : nullptr);
  for (const WindowFactor* f : selected) {
    std::vector<double*> params;
    for (const BlockRef& b : f->blocks) params.push_back(values.at(b).data());
    // A factor that cannot be evaluated at the linearization point (a feature behind a
    // camera at its first estimate) is left out rather than linearized at nonsense.
    std::vector<double> r(f->cost->num_residuals());
    if (!f->cost->Evaluate(params.data(), r.data(), nullptr)) {
      ++report.dropped_factors;
      continue;
    }
    problem.AddResidualBlock(f->cost.get(), f->loss.get(), params);
    ++report.factors;
    if (f->type == WindowFactor::Type::kRangeFacet && f->blocks.front().id != oldest)
      window.frames.at(f->blocks.front().id).facet_in_prior = true;
  }
  ceres::Problem::EvaluateOptions eo;
  std::vector<BlockRef> kept;
  std::map<BlockRef, int> column;  // tangent offset of each block in J
  int nm = 0, nk = 0;
  for (auto& [b, v] : values)
    if (marg.count(b)) {
      eo.parameter_blocks.push_back(v.data());
      column[b] = nm;
      nm += b.priorBlock().tangentSize();
    }
  for (auto& [b, v] : values)
    if (!marg.count(b)) {
      eo.parameter_blocks.push_back(v.data());
      kept.push_back(b);
      column[b] = nm + nk;
      nk += b.priorBlock().tangentSize();
    }
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(eo, nullptr, &residuals, nullptr, &crs))
    throw Error("marginalization: the factors cannot be evaluated");
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  const Eigen::Map<const Eigen::VectorXd> r(residuals.data(), residuals.size());

  // The change of variable of each moved feature, at the linearization point: the old
  // (α, β, ρ) in x_0's camera is the exact function f = g(f', T_a, T_0) of the new one in
  // its next keyframe a's camera, so the folded-in factors, functions of f, become
  // functions of (f', T_a, T_0) with J_f' = J_f ∂g/∂f', J_a += J_f ∂g/∂δT_a,
  // J_0 += J_f ∂g/∂δT_0; the residuals do not change (docs/sliding_window.md).
  std::map<uint64_t, Eigen::Vector3d> moved_lin;
  for (const auto& [track, anchor] : moved) {
    const BlockRef fb = BlockRef::feature(track), ab = BlockRef::pose(anchor),
                   ob = BlockRef::pose(oldest);
    if (!values.count(fb)) continue;
    const Eigen::Isometry3d T_a = isometryFromPoseBlock(values.at(ab).data());
    const Eigen::Isometry3d T_0 = isometryFromPoseBlock(values.at(ob).data());
    const Reanchored forward =
        reanchorFeature(InverseDepthFeature(values.at(fb).data()), T_0, T_a, T_IC);
    const Reanchored back = forward.valid ? reanchorFeature(forward.f, T_a, T_0, T_IC)
                                          : Reanchored{};
    if (!back.valid) throw Error("marginalization: a moved feature is behind a camera");
    const Eigen::MatrixXd J_f = J.middleCols<3>(column.at(fb));
    J.middleCols<3>(column.at(fb)) = J_f * back.J_feature;
    J.middleCols<6>(column.at(ab)) += J_f * back.J_old_anchor;
    J.middleCols<6>(column.at(ob)) += J_f * back.J_new_anchor;
    values.at(fb) = forward.f.vector();
    moved_lin.emplace(track, forward.f.vector());
  }

  // Square-root marginalization: a QR of the marginalized columns, Qᵀ[J_m J_k r] =
  // [R_m ∗ ∗; 0 J_k' r'], leaves [J_k' r'] as the square root of the Schur complement; a
  // second QR compresses it to at most nk rows. H is never formed.
  // The marginalized columns are scaled to unit norm first, so that the rank decision is
  // relative to each block's own information (a range feature's inverse depth at 12 km has
  // 1e12 times the information of a global position).
  Eigen::MatrixXd Jk_r(J.rows(), nk + 1);
  Jk_r << J.rightCols(nk), r;
  int rank_m = 0;
  if (nm > 0) {
    Eigen::MatrixXd Jm = J.leftCols(nm);
    for (int c = 0; c < nm; ++c)
      if (Jm.col(c).norm() > 0.0) Jm.col(c) /= Jm.col(c).norm();
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr_m(Jm);
    qr_m.setThreshold(options.marginalization_rank_tolerance);
    rank_m = static_cast<int>(qr_m.rank());
    Jk_r = qr_m.householderQ().transpose() * Jk_r;
  }
  const Eigen::MatrixXd rest = Jk_r.bottomRows(Jk_r.rows() - rank_m);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr_k(rest);
  const int rows = std::min<int>(static_cast<int>(rest.rows()), nk);
  const Eigen::MatrixXd R = qr_k.matrixQR().topRows(rows).triangularView<Eigen::Upper>();

  std::vector<PriorBlock> blocks;
  std::vector<Eigen::VectorXd> x_lin;
  for (const BlockRef& b : kept) {
    blocks.push_back(b.priorBlock());
    x_lin.push_back(values.at(b));
  }
  report.prior_tangent_size = nk;
  if (rows > 0 && nk > 0) {
    auto prior = std::make_shared<MarginalizationPrior>(MarginalizationPrior::fromSquareRoot(
        blocks, x_lin, R.leftCols(nk), R.col(nk)));
    report.prior_rank = prior->numResiduals();
    for (const auto& [track, f_lin] : moved_lin) window.features.at(track).block_lin = f_lin;
    for (size_t k = 0; k < kept.size(); ++k) window.setLinearizationPoint(kept[k], x_lin[k]);
    window.prior = WindowPrior{prior, kept};
  } else {
    window.prior.reset();
  }

  for (const BlockRef& b : marg) {
    if (b.kind != BlockRef::Kind::kFeature) continue;
    ++report.features;
    // Its observations up to the newest image are in the prior now.
    window.retired_tracks[b.id] = window.features.at(b.id).is_range_feature
                                      ? WindowState::kRetiredForGood
                                      : newest.frame;
    window.features.erase(b.id);
  }
  const Eigen::Isometry3d T_0 = isometryFromPoseBlock(window.frames.at(oldest).pose);
  for (const auto& [track, anchor] : moved) {
    WindowFeature& f = window.features.at(track);
    const WindowFrame& a = window.frames.at(anchor);
    const Reanchored now =
        reanchorFeature(InverseDepthFeature(f.block), T_0, isometryFromPoseBlock(a.pose), T_IC);
    if (!now.valid) throw Error("marginalization: a moved feature is behind its new anchor");
    const Eigen::Vector3d v = now.f.vector();
    std::copy(v.data(), v.data() + 3, f.block);
    // No factor of it was folded in (possible only without an anchor factor): it starts
    // afresh in its new anchor.
    if (!moved_lin.count(track)) f.block_lin.reset();
    f.anchor = anchor;
    f.anchor_uv = a.obs.at(track);
    f.bearing_from_beam = false;
    f.first_anchor_factors_in_prior = true;
    ++report.moved;
  }
  links.erase(oldest);
  window.frames.erase(oldest);
  return report;
}

}  // namespace sirvio

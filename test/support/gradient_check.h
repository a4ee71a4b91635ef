#pragma once

#include <ceres/cost_function.h>
#include <ceres/gradient_checker.h>
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "factors/pose_manifold.h"

// The one ceres::GradientChecker check of sirvio's cost functions (the tangent-space models
// themselves are checked with test/support/jacobian_check.h).
//
// GradientChecker differentiates the cost numerically (Ridders) through the blocks'
// manifolds. Its own verdict is entry-wise relative, which fails on entries that are
// structurally ~0 (a tiny rotation makes some exactly 1e-10; round-off-sized entries of a
// whitened Jacobian sit next to 1e4), where only round-off is compared. So every block is
// judged against a scale instead: |J − J_numeric|max ≤ tolerance · max(1, scale), the scale
// being the block's largest numeric entry or, with whole_jacobian_scale, that of all blocks
// (for a block that is round-off as a whole, e.g. a pose shared by beam and facet that moves
// both rigidly). With strict, GradientChecker's own verdict is required as well, as it should
// hold at generic states. The residual must be the same with and without Jacobians.
namespace sirvio::test {

struct GradientCheckOptions {
  double tolerance = 1e-6;        // of the block-scaled comparison
  double probe_precision = 1e-6;  // GradientChecker::Probe's relative precision (strict)
  // Ridders starts at max(|x|, step)·step·2⁵ per coordinate; Ceres' default 1e-2 would step
  // an inverse depth ρ = 1e-3 to −0.3, behind the anchor.
  double initial_step = 1e-7;
  bool strict = false;
  bool whole_jacobian_scale = false;
};

// The manifolds for blocks flagged as poses (PoseManifold) or Euclidean (nullptr).
inline std::vector<const ceres::Manifold*> poseManifolds(const std::vector<bool>& is_pose) {
  static const PoseManifold pose_manifold;
  std::vector<const ceres::Manifold*> manifolds;
  for (bool pose : is_pose) manifolds.push_back(pose ? &pose_manifold : nullptr);
  return manifolds;
}

inline ::testing::AssertionResult passesGradientChecker(
    const ceres::CostFunction& cost, const std::vector<const double*>& blocks,
    const std::vector<const ceres::Manifold*>& manifolds,
    const GradientCheckOptions& options = {}) {
  if (blocks.size() != cost.parameter_block_sizes().size() || manifolds.size() != blocks.size()) {
    return ::testing::AssertionFailure()
           << "the cost has " << cost.parameter_block_sizes().size() << " blocks, given "
           << blocks.size() << " blocks and " << manifolds.size() << " manifolds";
  }
  ceres::NumericDiffOptions numeric;
  numeric.ridders_relative_initial_step_size = options.initial_step;
  const ceres::GradientChecker checker(&cost, &manifolds, numeric);
  ceres::GradientChecker::ProbeResults results;
  const bool ceres_ok = checker.Probe(blocks.data(), options.probe_precision, &results);
  if (!results.return_value || results.local_numeric_jacobians.size() != blocks.size()) {
    return ::testing::AssertionFailure() << "the cost failed to evaluate\n" << results.error_log;
  }

  std::vector<double> r_plain(cost.num_residuals()), r_with(cost.num_residuals());
  std::vector<std::vector<double>> J(blocks.size());
  std::vector<double*> J_ptr;
  for (size_t b = 0; b < blocks.size(); ++b) {
    J[b].resize(cost.num_residuals() * cost.parameter_block_sizes()[b]);
    J_ptr.push_back(J[b].data());
  }
  if (!cost.Evaluate(blocks.data(), r_plain.data(), nullptr) ||
      !cost.Evaluate(blocks.data(), r_with.data(), J_ptr.data()) || r_plain != r_with) {
    return ::testing::AssertionFailure() << "the residual differs with Jacobians\n"
                                         << results.error_log;
  }

  double whole = 0.0;
  for (const auto& N : results.local_numeric_jacobians)
    whole = std::max(whole, N.cwiseAbs().maxCoeff());
  for (size_t b = 0; b < blocks.size(); ++b) {
    const ceres::Matrix& N = results.local_numeric_jacobians[b];
    const double scale =
        std::max(1.0, options.whole_jacobian_scale ? whole : N.cwiseAbs().maxCoeff());
    const double worst = (results.local_jacobians[b] - N).cwiseAbs().maxCoeff();
    if (worst > options.tolerance * scale) {
      return ::testing::AssertionFailure() << "block " << b << ": worst |diff| " << worst << " > "
                                           << options.tolerance << " x " << scale << "\n"
                                           << results.error_log;
    }
  }
  if (options.strict && !ceres_ok) {
    return ::testing::AssertionFailure() << "GradientChecker's entry-wise verdict\n"
                                         << results.error_log;
  }
  return ::testing::AssertionSuccess();
}

}  // namespace sirvio::test

#include "backend_sliding/facet_gate.h"

#include <Eigen/Core>

#include "backend_sliding/covariance_recovery.h"

namespace sirvio {

FacetGateCounts gateNewFacets(ceres::Problem& problem, WindowState& window,
                              std::vector<WindowFactor>* factors, double threshold) {
  FacetGateCounts counts;
  std::vector<ceres::ResidualBlockId> ids;
  problem.GetResidualBlocks(&ids);  // in the order they were added: that of *factors
  std::vector<ceres::ResidualBlockId> others;
  std::vector<size_t> fresh;
  for (size_t k = 0; k < factors->size(); ++k) {
    const WindowFactor& f = (*factors)[k];
    if (f.type == WindowFactor::Type::kRangeFacet &&
        window.frames.at(f.blocks.front().id).facet_gate == WindowFrame::FacetGate::kUntested)
      fresh.push_back(k);
    else
      others.push_back(ids[k]);
  }
  if (fresh.empty()) return counts;

  std::vector<bool> erase(factors->size(), false);
  const WindowSquareRoot root = windowSquareRoot(problem, window, others);
  for (size_t k : fresh) {
    if (!root.ok) {
      ++counts.untestable;
      erase[k] = true;
      continue;
    }
    const WindowFactor& f = (*factors)[k];
    // Ceres' own evaluation: the raw whitened residual (no loss) and its Jacobians in each
    // block's tangent space (PoseManifold applied).
    std::vector<Eigen::Matrix<double, 1, Eigen::Dynamic>> J_tangent;
    std::vector<double*> jacobians;
    for (const BlockRef& b : f.blocks)
      J_tangent.emplace_back(1, problem.ParameterBlockTangentSize(window.block(b)));
    for (auto& J : J_tangent) jacobians.push_back(J.data());
    double cost = 0.0, r = 0.0;
    bool accepted = false;
    if (problem.EvaluateResidualBlock(ids[k], false, &cost, &r, jacobians.data())) {
      Eigen::RowVectorXd j = Eigen::RowVectorXd::Zero(root.R.cols());
      for (size_t b = 0; b < f.blocks.size(); ++b)
        j.segment(root.column.at(window.block(f.blocks[b])), J_tangent[b].cols()) +=
            J_tangent[b];
      accepted = r * r / (1.0 + root.marginalVariance(j)) <= threshold;
    }
    ++counts.tested;
    window.frames.at(f.blocks.front().id).facet_gate =
        accepted ? WindowFrame::FacetGate::kAccepted : WindowFrame::FacetGate::kGated;
    if (!accepted) {
      ++counts.gated;
      erase[k] = true;
    }
  }
  std::vector<WindowFactor> kept;
  for (size_t k = 0; k < factors->size(); ++k)
    if (!erase[k]) kept.push_back(std::move((*factors)[k]));
  *factors = std::move(kept);
  return counts;
}

}  // namespace sirvio

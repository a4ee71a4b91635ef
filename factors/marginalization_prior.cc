#include "factors/marginalization_prior.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/error.h"
#include "core/so3.h"
#include "factors/pose_manifold.h"

namespace sirvio {

namespace {

// x ⊟ x_lin for one block, and optionally ∂(x ⊞ δ ⊟ x_lin)/∂δ at δ = 0.
Eigen::VectorXd blockMinus(const PriorBlock& b, const double* x, const Eigen::VectorXd& x_lin,
                           Eigen::MatrixXd* D) {
  const Eigen::Map<const Eigen::VectorXd> xv(x, b.ambient_size);
  if (b.kind == PriorBlock::Kind::kEuclidean) {
    if (D) D->setIdentity(b.ambient_size, b.ambient_size);
    return xv - x_lin;
  }
  Eigen::VectorXd d(6);
  d.head<3>() = posePosition(x) - posePosition(x_lin.data());
  d.tail<3>() = so3::Log(poseQuaternion(x_lin.data()).conjugate() * poseQuaternion(x));
  if (D) {
    // Log(R_linᵀ R Exp(δθ)) ≈ φ + Jr⁻¹(φ) δθ  (Forster eq. 9).
    D->setIdentity(6, 6);
    D->bottomRightCorner<3, 3>() = so3::rightJacobianInverse(d.tail<3>());
  }
  return d;
}

// Pseudo-inverse square root pieces of a symmetric PSD matrix: A ≈ V Λ Vᵀ over the
// eigenvalues above `min_eigenvalue`.
struct ClippedEigenDecomposition {
  Eigen::MatrixXd V;
  Eigen::VectorXd lambda;
};
ClippedEigenDecomposition clippedEigen(const Eigen::MatrixXd& A, double min_eigenvalue) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (A + A.transpose()));
  if (es.info() != Eigen::Success) throw Error("marginalization: eigen-decomposition failed");
  std::vector<int> keep;
  for (int k = 0; k < es.eigenvalues().size(); ++k)
    if (es.eigenvalues()[k] > min_eigenvalue) keep.push_back(k);
  ClippedEigenDecomposition out{Eigen::MatrixXd(A.rows(), keep.size()),
                                Eigen::VectorXd(keep.size())};
  for (size_t k = 0; k < keep.size(); ++k) {
    out.V.col(k) = es.eigenvectors().col(keep[k]);
    out.lambda[k] = es.eigenvalues()[keep[k]];
  }
  return out;
}

}  // namespace

MarginalizationPrior::MarginalizationPrior(const std::vector<PriorBlock>& blocks,
                                           const std::vector<bool>& marginalize,
                                           const std::vector<Eigen::VectorXd>& x_lin,
                                           const Eigen::MatrixXd& H, const Eigen::VectorXd& g,
                                           const MarginalizationOptions& options) {
  if (blocks.size() != marginalize.size() || blocks.size() != x_lin.size())
    throw Error("marginalization: blocks, marginalize flags and x_lin differ in length");
  std::vector<int> m_idx, k_idx;  // tangent indices to marginalize and to keep
  int offset = 0;
  for (size_t b = 0; b < blocks.size(); ++b) {
    if (x_lin[b].size() != blocks[b].ambient_size)
      throw Error("marginalization: x_lin of a block has the wrong size");
    const int n = blocks[b].tangentSize();
    for (int i = 0; i < n; ++i) (marginalize[b] ? m_idx : k_idx).push_back(offset + i);
    if (!marginalize[b]) {
      offsets_.push_back(static_cast<int>(k_idx.size()) - n);
      blocks_.push_back(blocks[b]);
      x_lin_.push_back(x_lin[b]);
    }
    offset += n;
  }
  if (H.rows() != offset || H.cols() != offset || g.size() != offset)
    throw Error("marginalization: H and g do not match the blocks' tangent sizes");

  const int nm = static_cast<int>(m_idx.size()), nk = static_cast<int>(k_idx.size());
  Eigen::MatrixXd Hmm(nm, nm), Hkm(nk, nm), Hkk(nk, nk);
  Eigen::VectorXd gm(nm), gk(nk);
  for (int i = 0; i < nm; ++i) {
    gm[i] = g[m_idx[i]];
    for (int j = 0; j < nm; ++j) Hmm(i, j) = H(m_idx[i], m_idx[j]);
  }
  for (int i = 0; i < nk; ++i) {
    gk[i] = g[k_idx[i]];
    for (int j = 0; j < nm; ++j) Hkm(i, j) = H(k_idx[i], m_idx[j]);
    for (int j = 0; j < nk; ++j) Hkk(i, j) = H(k_idx[i], k_idx[j]);
  }
  // Schur complement with a clipped pseudo-inverse of H_mm (a marginalized block may be
  // unconstrained in some direction, e.g. a feature seen without parallax).
  Eigen::MatrixXd S = Hkk;
  Eigen::VectorXd s = gk;
  if (nm > 0) {
    const ClippedEigenDecomposition em = clippedEigen(Hmm, options.min_eigenvalue);
    const Eigen::MatrixXd HkmV = Hkm * em.V;
    const Eigen::VectorXd inv_lambda = em.lambda.cwiseInverse();
    S -= HkmV * inv_lambda.asDiagonal() * HkmV.transpose();
    s -= HkmV * (inv_lambda.asDiagonal() * (em.V.transpose() * gm));
  }
  // S = V Λ Vᵀ; ½‖r₀ + J δ‖² with J = Λ^½ Vᵀ, r₀ = Λ^-½ Vᵀ s has Hessian S and gradient s.
  const ClippedEigenDecomposition es = clippedEigen(S, options.min_eigenvalue);
  J_ = es.lambda.cwiseSqrt().asDiagonal() * es.V.transpose();
  r0_ = es.lambda.cwiseSqrt().cwiseInverse().asDiagonal() * (es.V.transpose() * s);
}

MarginalizationPrior MarginalizationPrior::fromSquareRoot(const std::vector<PriorBlock>& blocks,
                                                          const std::vector<Eigen::VectorXd>& x_lin,
                                                          const Eigen::MatrixXd& J,
                                                          const Eigen::VectorXd& r0) {
  if (blocks.size() != x_lin.size())
    throw Error("marginalization: blocks and x_lin differ in length");
  MarginalizationPrior prior;
  int offset = 0;
  for (size_t b = 0; b < blocks.size(); ++b) {
    if (x_lin[b].size() != blocks[b].ambient_size)
      throw Error("marginalization: x_lin of a block has the wrong size");
    prior.offsets_.push_back(offset);
    offset += blocks[b].tangentSize();
  }
  if (J.cols() != offset || J.rows() != r0.size())
    throw Error("marginalization: J and r0 do not match the blocks' tangent sizes");
  prior.blocks_ = blocks;
  prior.x_lin_ = x_lin;
  prior.J_ = J;
  prior.r0_ = r0;
  return prior;
}

Eigen::VectorXd MarginalizationPrior::residual(
    const std::vector<const double*>& x, std::vector<Eigen::MatrixXd>* tangent_jacobians) const {
  if (x.size() != blocks_.size()) throw Error("marginalization prior: wrong number of blocks");
  Eigen::VectorXd r = r0_;
  if (tangent_jacobians) tangent_jacobians->resize(blocks_.size());
  Eigen::MatrixXd D;
  for (size_t b = 0; b < blocks_.size(); ++b) {
    const int n = blocks_[b].tangentSize();
    const auto Jb = J_.middleCols(offsets_[b], n);
    r += Jb * blockMinus(blocks_[b], x[b], x_lin_[b], tangent_jacobians ? &D : nullptr);
    if (tangent_jacobians) (*tangent_jacobians)[b] = Jb * D;
  }
  return r;
}

int MarginalizationBuilder::addBlock(const PriorBlock& block, const double* value,
                                     bool marginalize) {
  blocks_.push_back(block);
  values_.push_back(Eigen::Map<const Eigen::VectorXd>(value, block.ambient_size));
  marginalize_.push_back(marginalize);
  offsets_.push_back(tangent_size_);
  tangent_size_ += block.tangentSize();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(tangent_size_, tangent_size_);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(tangent_size_);
  H.topLeftCorner(H_.rows(), H_.cols()) = H_;
  g.head(g_.size()) = g_;
  H_ = std::move(H);
  g_ = std::move(g);
  return static_cast<int>(blocks_.size()) - 1;
}

void MarginalizationBuilder::addResidual(const ceres::CostFunction& cost,
                                         const ceres::LossFunction* loss,
                                         const std::vector<int>& block_indices) {
  const auto& sizes = cost.parameter_block_sizes();
  if (sizes.size() != block_indices.size())
    throw Error("marginalization: residual block count differs from the cost function's");
  const int m = cost.num_residuals();
  std::vector<const double*> params;
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J_amb;
  std::vector<double*> jac_ptrs;
  for (size_t k = 0; k < block_indices.size(); ++k) {
    const int b = block_indices[k];
    if (b < 0 || b >= static_cast<int>(blocks_.size()) || sizes[k] != blocks_[b].ambient_size)
      throw Error("marginalization: residual names an unknown block or one of another size");
    params.push_back(values_[b].data());
    J_amb.emplace_back(m, sizes[k]);
  }
  for (auto& J : J_amb) jac_ptrs.push_back(J.data());
  Eigen::VectorXd r(m);
  if (!cost.Evaluate(params.data(), r.data(), jac_ptrs.data()))
    throw Error("marginalization: a cost function failed to evaluate");

  std::vector<Eigen::MatrixXd> J_t(block_indices.size());
  for (size_t k = 0; k < block_indices.size(); ++k) {
    const PriorBlock& b = blocks_[block_indices[k]];
    J_t[k] = b.kind == PriorBlock::Kind::kPose
                 ? Eigen::MatrixXd(J_amb[k] * posePlusJacobian(params[k]))
                 : Eigen::MatrixXd(J_amb[k]);
  }
  if (loss) {
    // Triggs et al., "Bundle Adjustment — A Modern Synthesis", Sec. 4.3: the rescaling under
    // which the robustified cost has the Gauss-Newton Hessian Ceres uses.
    const double sq = r.squaredNorm();
    double rho[3];
    loss->Evaluate(sq, rho);
    const double sqrt_rho1 = std::sqrt(rho[1]);
    double residual_scaling = sqrt_rho1, alpha_sq_norm = 0.0;
    if (sq > 0.0 && rho[2] > 0.0) {
      const double D = 1.0 + 2.0 * sq * rho[2] / rho[1];
      const double alpha = 1.0 - std::sqrt(D);
      residual_scaling = sqrt_rho1 / (1.0 - alpha);
      alpha_sq_norm = alpha / sq;
    }
    for (auto& J : J_t) J = sqrt_rho1 * (J - alpha_sq_norm * r * (r.transpose() * J));
    r *= residual_scaling;
  }
  for (size_t a = 0; a < block_indices.size(); ++a) {
    const int oa = offsets_[block_indices[a]];
    g_.segment(oa, J_t[a].cols()) += J_t[a].transpose() * r;
    for (size_t b = 0; b < block_indices.size(); ++b) {
      const int ob = offsets_[block_indices[b]];
      H_.block(oa, ob, J_t[a].cols(), J_t[b].cols()) += J_t[a].transpose() * J_t[b];
    }
  }
}

MarginalizationPrior MarginalizationBuilder::build(const MarginalizationOptions& options) const {
  return MarginalizationPrior(blocks_, marginalize_, values_, H_, g_, options);
}

MarginalizationPriorCost::MarginalizationPriorCost(
    std::shared_ptr<const MarginalizationPrior> prior)
    : prior_(std::move(prior)) {
  // Ceres rejects a residual block without residuals; such a prior carries no information.
  if (prior_->numResiduals() == 0)
    throw Error("marginalization prior has rank 0: nothing to add to the problem");
  set_num_residuals(prior_->numResiduals());
  for (const PriorBlock& b : prior_->blocks())
    mutable_parameter_block_sizes()->push_back(b.ambient_size);
}

bool MarginalizationPriorCost::Evaluate(double const* const* parameters, double* residuals,
                                        double** jacobians) const {
  const size_t nb = prior_->blocks().size();
  const std::vector<const double*> x(parameters, parameters + nb);
  std::vector<Eigen::MatrixXd> J_t;
  const Eigen::VectorXd r = prior_->residual(x, jacobians ? &J_t : nullptr);
  Eigen::Map<Eigen::VectorXd>(residuals, r.size()) = r;
  if (!jacobians) return true;
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  for (size_t b = 0; b < nb; ++b) {
    if (!jacobians[b]) continue;
    const PriorBlock& block = prior_->blocks()[b];
    Eigen::Map<RowMajor> J(jacobians[b], r.size(), block.ambient_size);
    if (block.kind == PriorBlock::Kind::kPose)
      J = J_t[b] * poseMinusJacobian(parameters[b]);
    else
      J = J_t[b];
  }
  return true;
}

}  // namespace sirvio

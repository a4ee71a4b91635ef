#pragma once

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

// The marginalization prior of a sliding-window smoother (Leutenegger et al., OKVIS, IJRR
// 2015, Sec. 3.5; Qin et al., VINS-Mono, T-RO 2018, Sec. VI-D):
//
//   r(x) = r₀ + J · (x ⊟ x_lin)
//
// over the blocks kept after a Schur complement, with x_lin their linearization point held
// fixed (first-estimate Jacobians) and ⊟ the PoseManifold Minus for poses, plain difference
// otherwise. J and r₀ come from the eigen-decomposition of the Schur complement with the
// eigenvalues below a threshold dropped, so a rank-deficient prior (the unobservable yaw and
// position of VIO) stays exactly rank-deficient instead of gaining spurious information.
namespace sirvio {

// A parameter block of a prior: a 7-double PoseManifold pose, or a Euclidean vector.
struct PriorBlock {
  enum class Kind { kEuclidean, kPose };
  Kind kind = Kind::kEuclidean;
  int ambient_size = 0;  // 7 for a pose

  static PriorBlock pose() { return {Kind::kPose, 7}; }
  static PriorBlock euclidean(int size) { return {Kind::kEuclidean, size}; }
  int tangentSize() const { return kind == Kind::kPose ? 6 : ambient_size; }
};

struct MarginalizationOptions {
  // Eigenvalues of the Schur complement (and of the marginalized block, when inverting it)
  // at or below this are treated as zero; VINS-Mono's value.
  double min_eigenvalue = 1e-8;
};

class MarginalizationPrior {
 public:
  // `H` and `g` are the Gauss-Newton Hessian JᵀJ and gradient Jᵀr of ½‖r(x ⊞ δ)‖² in the
  // tangent coordinates δ of `blocks` at `x_lin` (the blocks' ambient values, in order).
  // Blocks with marginalize[k] are eliminated; the prior is over the others, in order.
  MarginalizationPrior(const std::vector<PriorBlock>& blocks, const std::vector<bool>& marginalize,
                       const std::vector<Eigen::VectorXd>& x_lin, const Eigen::MatrixXd& H,
                       const Eigen::VectorXd& g, const MarginalizationOptions& options = {});

  // A prior already in square-root form, r(x) = r₀ + J (x ⊟ x_lin) over `blocks` (all kept),
  // as a square-root marginalizer produces it by QR without ever forming H (Demmel et al.,
  // "Square Root Marginalization for Sliding-Window Bundle Adjustment", ICCV 2021). H = JᵀJ
  // squares the condition number, which a high-altitude window cannot afford.
  static MarginalizationPrior fromSquareRoot(const std::vector<PriorBlock>& blocks,
                                             const std::vector<Eigen::VectorXd>& x_lin,
                                             const Eigen::MatrixXd& J, const Eigen::VectorXd& r0);

  // The kept blocks and their linearization point.
  const std::vector<PriorBlock>& blocks() const { return blocks_; }
  const std::vector<Eigen::VectorXd>& linearizationPoint() const { return x_lin_; }
  int tangentSize() const { return static_cast<int>(J_.cols()); }
  // The rank of the prior: its number of residuals.
  int numResiduals() const { return static_cast<int>(J_.rows()); }
  const Eigen::MatrixXd& jacobian() const { return J_; }
  const Eigen::VectorXd& r0() const { return r0_; }

  // r(x) at the kept blocks' values x[k] (ambient); when `tangent_jacobians` is given, fills
  // ∂r/∂δ_k for x_k ⊞ δ_k (numResiduals × tangent size of block k).
  Eigen::VectorXd residual(const std::vector<const double*>& x,
                           std::vector<Eigen::MatrixXd>* tangent_jacobians = nullptr) const;

 private:
  MarginalizationPrior() = default;

  std::vector<PriorBlock> blocks_;
  std::vector<Eigen::VectorXd> x_lin_;
  std::vector<int> offsets_;  // tangent offset of each kept block
  Eigen::MatrixXd J_;
  Eigen::VectorXd r0_;
};

// Collects the residuals touching the blocks to marginalize and builds the prior from their
// linearization at the blocks' current values. Blocks are named by index (the order of
// addBlock calls), never by pointer; the smoother maps its typed ids to these indices.
class MarginalizationBuilder {
 public:
  // Adds a block with its current ambient value; returns its index.
  int addBlock(const PriorBlock& block, const double* value, bool marginalize);
  // Adds a residual over the given blocks. The cost function is evaluated at once (so it
  // need not outlive the call), with Ceres' ambient Jacobians mapped to tangent space by
  // the block's Plus Jacobian; a robust loss is folded in as Ceres' solver does (Triggs
  // correction, as in ceres/corrector.h).
  void addResidual(const ceres::CostFunction& cost, const ceres::LossFunction* loss,
                   const std::vector<int>& block_indices);
  MarginalizationPrior build(const MarginalizationOptions& options = {}) const;

  const Eigen::MatrixXd& hessian() const { return H_; }
  const Eigen::VectorXd& gradient() const { return g_; }

 private:
  std::vector<PriorBlock> blocks_;
  std::vector<Eigen::VectorXd> values_;
  std::vector<bool> marginalize_;
  std::vector<int> offsets_;
  int tangent_size_ = 0;
  Eigen::MatrixXd H_;
  Eigen::VectorXd g_;
};

// The Ceres cost of a prior, over its kept blocks in order (7 doubles for a pose, which must
// use PoseManifold). Throws Error for a prior of rank 0.
class MarginalizationPriorCost final : public ceres::CostFunction {
 public:
  explicit MarginalizationPriorCost(std::shared_ptr<const MarginalizationPrior> prior);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::shared_ptr<const MarginalizationPrior> prior_;
};

}  // namespace sirvio

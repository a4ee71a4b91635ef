#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <memory>

#include "core/types.h"
#include "factors/imu_preintegration.h"
#include "factors/pose_block.h"

// The IMU preintegration residual between keyframes i and j [F eq. 45] and its Ceres wrapper.
//
//   r_ΔR = Log( ΔR(b_g,i)ᵀ R_iᵀ R_j )
//   r_Δv = R_iᵀ (v_j − v_i − g Δt) − Δv(b_g,i, b_a,i)
//   r_Δp = R_iᵀ (p_j − p_i − v_i Δt − ½ g Δt²) − Δp(b_g,i, b_a,i)
//   r_bg = b_g,j − b_g,i
//   r_ba = b_a,j − b_a,i
//
// with the first-order bias correction of ΔR, Δv, Δp [F eq. 44]. Jacobians are taken in the
// tangent spaces of sirvio: pose [δp δθ] with p + δp and R Exp(δθ) (PoseManifold), speed-bias
// [δv δb_g δb_a] additive; see docs/factors.md for their derivation.
namespace sirvio {

using Matrix15x6 = Eigen::Matrix<double, 15, 6>;
using Matrix15x9 = Eigen::Matrix<double, 15, 9>;

// The unwhitened residual; each Jacobian pointer may be null. The EKF whitens with
// preint.residualCovariance(), the smoother with its square root (ImuCostFunction).
Vector15 imuResidual(const ImuPreintegration& preint, const NavState& state_i,
                     const NavState& state_j, Matrix15x6* J_pose_i = nullptr,
                     Matrix15x9* J_speed_bias_i = nullptr, Matrix15x6* J_pose_j = nullptr,
                     Matrix15x9* J_speed_bias_j = nullptr);

// Ceres cost over [pose_i (7), speed_bias_i (9), pose_j (7), speed_bias_j (9)], whitened by
// the square-root information of the preintegration. The pose blocks must use
// PoseManifold. The preintegration is shared, not copied: if it is re-preintegrated
// (repropagate), build a new cost function; Evaluate() refuses a stale one (returns false).
class ImuCostFunction final : public ceres::SizedCostFunction<15, 7, 9, 7, 9> {
 public:
  explicit ImuCostFunction(std::shared_ptr<const ImuPreintegration> preint);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const ImuPreintegration& preintegration() const { return *preint_; }
  const Matrix15& sqrtInformation() const { return sqrt_information_; }

 private:
  std::shared_ptr<const ImuPreintegration> preint_;
  uint64_t revision_;
  Matrix15 sqrt_information_;
};

}  // namespace sirvio

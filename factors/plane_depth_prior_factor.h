#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/lrf_beam.h"

// The planar depth initialization as a measurement of the smoother (docs/sliding_window.md,
// "Depth prior"): the EKF augments its state with a new feature's plane depth and the Civera
// σ_ρ = ratio·ρ (backend_ekf/feature_init.h), so the same information enters the smoother as
// a factor on the anchor pose and the feature,
//     r = (ρ − N(q_WIa; α, β) / D) / σ,        N = e_zᵀ R_WIa R_IC [α, β, 1]ᵀ,
// with, as in factors/plane_inverse_depth.h,
//   kLrfHit:     D = e_zᵀ R_WIa R_IC (o + r_L d_L), the horizontal plane through the anchor
//                image's LRF hit point (a function of the attitude and the reading alone);
//   kFixedDepth: D = D₀ = h − e_zᵀ p_WC at creation, the pose prior's ground plane, held
//                fixed so that the position gets no Jacobian: the plane is placed by the prior,
//                and the altitude above it must not be learnt from it (the EKF does the same).
// σ is fixed at creation: σ² = (ratio·ρ₀)² + (∂ρ/∂r_L σ_r)².
namespace sirvio {

struct PlaneDepthPrior {
  enum class Plane { kLrfHit, kFixedDepth };
  Plane plane = Plane::kLrfHit;
  double range = 0.0;  // kLrfHit: the anchor image's LRF reading, m
  double depth = 0.0;  // kFixedDepth: D₀, m
  double sigma = 1.0;  // 1/m
};

// Residual ρ − N/D (unwhitened) and its Jacobians in the tangent space [δp δθ] of T_WIa and
// w.r.t. (α, β, ρ): [0, −∂N/∂θ/D + (N/D)∂D/∂θ/D] and [−∂N/∂(α, β)/D, 1]. False, writing
// nothing, where D is 0 or not finite.
bool planeDepthPriorResidual(const PlaneDepthPrior& prior, const Eigen::Vector3d& feature,
                             const Eigen::Isometry3d& T_WIa, const Eigen::Isometry3d& T_IC,
                             const LrfBeam& beam, double* residual,
                             Eigen::Matrix<double, 1, 6>* J_pose = nullptr,
                             Eigen::RowVector3d* J_feature = nullptr);

// Ceres wrapper, whitened by σ; blocks: anchor pose [p_WIa, q_WIa] (7, PoseManifold),
// feature [α, β, ρ] (3). T_IC and the beam are fixed.
class PlaneDepthPriorCostFunction final : public ceres::SizedCostFunction<1, 7, 3> {
 public:
  PlaneDepthPriorCostFunction(const PlaneDepthPrior& prior, const Eigen::Isometry3d& T_IC,
                              const LrfBeam& beam);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  PlaneDepthPrior prior_;
  Eigen::Isometry3d T_IC_;
  LrfBeam beam_;
};

}  // namespace sirvio

#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "factors/anchored_inverse_depth.h"

// Anchored inverse-depth reprojection (the paper's SLAM update, eqs. EKF_measurement_function
// and EKF_SLAMupdate1; Civera et al. T-RO 2008): a feature (α, β, ρ) anchored in camera a,
// observed at normalized coordinates z in camera j. Derivation: docs/factors.md.
//
// The point in C_j is never formed by dividing by ρ. Its ρ-scaled version
//     h = ρ·p_Cj = R_CjCa·[α, β, 1]ᵀ + ρ·p_CjCa
// projects to the same (x/z, y/z) for ρ > 0, is affine in ρ (finite as ρ → 0, a point at
// infinity) and is exactly [α, β, 1] when j = a, so that the residual then depends only on
// (α, β) and the two pose Jacobians cancel.
namespace sirvio {

using Matrix23 = Eigen::Matrix<double, 2, 3>;
using Matrix26 = Eigen::Matrix<double, 2, 6>;

// Residual z − (h_x/h_z, h_y/h_z) and its Jacobians in the tangent spaces [δp δθ] of the
// anchor IMU pose T_WIa, the observing IMU pose T_WIj and the extrinsics T_IC, and w.r.t.
// (α, β, ρ). Returns false, writing nothing, when the point is not in front of camera j
// (h_z ≤ 0) or lies behind its anchor (ρ < 0).
bool reprojectionResidual(const Eigen::Vector2d& z_meas, const InverseDepthFeature& f,
                          const Eigen::Isometry3d& T_WIa, const Eigen::Isometry3d& T_WIj,
                          const Eigen::Isometry3d& T_IC, Eigen::Vector2d* residual,
                          Matrix26* J_anchor = nullptr, Matrix26* J_observer = nullptr,
                          Matrix23* J_feature = nullptr, Matrix26* J_extrinsic = nullptr);

// The anchor camera's own observation (j = a): z − (α, β); its Jacobian w.r.t. (α, β, ρ) is
// [−I₂, 0]. Always valid.
Eigen::Vector2d anchorReprojectionResidual(const Eigen::Vector2d& z_meas,
                                           const InverseDepthFeature& f,
                                           Matrix23* J_feature = nullptr);

// Standard deviation of a normalized coordinate for a pixel noise σ_px and focal length f.
inline double normalizedSigma(double pixel_sigma, double focal_px) {
  return pixel_sigma / focal_px;
}

// Ceres wrapper, residual whitened by σ (normalized units, see normalizedSigma). Parameter
// blocks: anchor pose [p_WIa, q_WIa] (7, PoseManifold), observing pose [p_WIj, q_WIj] (7,
// PoseManifold), feature [α, β, ρ] (3). T_IC is held fixed. The anchor and the observing
// pose must be different blocks (Ceres forbids a block twice); for j = a use
// AnchorReprojectionCostFunction. Evaluate returns false where the model is invalid.
class ReprojectionCostFunction final : public ceres::SizedCostFunction<2, 7, 7, 3> {
 public:
  ReprojectionCostFunction(const Eigen::Vector2d& z_meas, double sigma,
                           const Eigen::Isometry3d& T_IC);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector2d z_meas_;
  double inv_sigma_;
  Eigen::Isometry3d T_IC_;
};

// As ReprojectionCostFunction with T_IC estimated: blocks anchor pose (7), observing pose
// (7), feature (3), T_IC as [p_IC, q_IC] (7, PoseManifold).
class ReprojectionExtrinsicsCostFunction final : public ceres::SizedCostFunction<2, 7, 7, 3, 7> {
 public:
  ReprojectionExtrinsicsCostFunction(const Eigen::Vector2d& z_meas, double sigma);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector2d z_meas_;
  double inv_sigma_;
};

// The anchor frame's observation (j = a), whitened by σ; one block, the feature (3).
class AnchorReprojectionCostFunction final : public ceres::SizedCostFunction<2, 3> {
 public:
  AnchorReprojectionCostFunction(const Eigen::Vector2d& z_meas, double sigma);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector2d z_meas_;
  double inv_sigma_;
};

}  // namespace sirvio

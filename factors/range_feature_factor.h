#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "core/lrf_beam.h"
#include "factors/anchored_inverse_depth.h"

// Range-anchored inverse depth: the paper's range feature (eq. range-feat-initialization).
// At its anchor frame a range feature is the point where the LRF beam meets the scene, so
// its position in C_a is o + r·d (beam origin o, unit direction d, both in C_a, from T_CL) and
// the LRF reading r constrains (α, β, ρ) without any terrain assumption.
//
// Predicted range: the feature's distance ALONG THE BEAM from the LRF origin,
//     r̂(α, β, ρ) = dᵀ(b/ρ − o) = dᵀb/ρ − dᵀo,          b = [α, β, 1]ᵀ,
// i.e. the projection of the feature onto the beam. For identity T_CL (o = 0, d = e_z) this is
// dᵀb/ρ = 1/ρ exactly, whatever (α, β): the paper's ρ₀ = 1/z_r. A feature slightly off the
// beam (pixel noise) is charged nothing for its perpendicular offset, which the range does not
// measure, whereas the Euclidean distance |b/ρ − o| would add offset²/2r. docs/factors.md.
namespace sirvio {

// Residual r_meas − r̂ and its 1×3 Jacobian w.r.t. (α, β, ρ):
//     ∂r/∂(α, β, ρ) = −[d_x/ρ, d_y/ρ, −dᵀb/ρ²].
// No pose enters: the range and the feature share the anchor frame. Returns false, writing
// nothing, for ρ ≤ 0 or a feature behind the LRF origin (r̂ ≤ 0).
bool rangeFeatureResidual(double range_meas, const InverseDepthFeature& f, const LrfBeam& beam,
                          double* residual, Eigen::RowVector3d* J_feature = nullptr);

// A new range feature's state and covariance for the EKF's state augmentation (paper eq.
// range-feat-initialization): (α, β, ρ) of o + r·d and, to first order,
//     Σ = σ_r² J_r J_rᵀ + σ_uv² diag(1, 1, 0),     J_r = ∂(α, β, ρ)/∂r,
// where σ_uv (normalized units) is the image uncertainty of the beam's spot. For identity T_CL
// that is (0, 0, 1/r) with Σ = diag(σ_uv², σ_uv², σ_r²/r⁴): the paper's "σ₀ = σ_LRF" is the
// range σ mapped through ρ = 1/r.
struct RangeFeatureInit {
  bool valid = false;  // false when o + r·d is not in front of the camera, or r ≤ 0
  InverseDepthFeature feature;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};
RangeFeatureInit initRangeFeature(double range, double sigma_range, const LrfBeam& beam,
                                  double sigma_normalized = 0.0);

// Ceres wrapper, whitened by σ_LRF (m); one block, the feature [α, β, ρ] (3).
class RangeFeatureCostFunction final : public ceres::SizedCostFunction<1, 3> {
 public:
  RangeFeatureCostFunction(double range_meas, double sigma, const LrfBeam& beam);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double range_meas_;
  double inv_sigma_;
  LrfBeam beam_;
};

}  // namespace sirvio

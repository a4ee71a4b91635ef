#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <vector>

#include "core/lrf_beam.h"
#include "factors/anchored_inverse_depth.h"
#include "factors/parameter_ids.h"

// Range facet, xVIO's baseline (Delaune, Bayard, Brockers, "Range-Visual-Inertial Odometry:
// Scale Observability Without Excitation", RA-L 2021): the LRF range predicted by intersecting
// the beam with the plane through three anchored inverse-depth features (the Delaunay
// triangle the beam falls in), assuming the terrain is flat over that triangle.
//
// Prediction: the RANGE ALONG THE BEAM, t in X = o_W + t·d_W, because that is what the LRF
// measures. The depth of X along the camera's optical axis would be t·(d_C)_z; the two agree
// only for a beam on the optical axis. With P1..P3 the features' world points,
// n = (P2 − P1) × (P3 − P1), n̂ = n/|n|, and the beam (o_W, d_W) of the observing camera k:
//     t = n̂ᵀ(P1 − o_W) / n̂ᵀd_W,                residual r_meas − t.
// Jacobians: ∂t/∂P_i = λ_i n̂ᵀ/(n̂ᵀd) with λ the barycentric coordinates of X in the triangle,
// ∂t/∂o = −n̂ᵀ/(n̂ᵀd), ∂t/∂d = −t n̂ᵀ/(n̂ᵀd); derivation in docs/factors.md.
namespace sirvio {

enum class FacetStatus {
  kValid,
  kFeatureBehindAnchor,  // some ρ ≤ 0: no finite world point
  kDegenerateTriangle,   // the three points are (nearly) collinear or coincide
  kGrazing,              // the beam is (nearly) parallel to the plane
  kBehindBeam,           // the plane is hit at t ≤ 0
};
const char* toString(FacetStatus status);

struct RangeFacetOptions {
  // Sine of the smallest angle between beam and plane; below it the facet is grazing
  // (0.0175 ≈ 1°), where t and its Jacobians grow like 1/sine.
  double min_beam_plane_sine = 0.0175;
  // Smallest triangle shape |n| / L_max² (L_max the longest edge; √3/2 for an equilateral
  // triangle, 0 for collinear points).
  double min_triangle_shape = 1e-3;
};

// The beam–plane intersection and its diagnostics, in the frame of its inputs.
struct FacetHit {
  FacetStatus status = FacetStatus::kDegenerateTriangle;
  double range = 0.0;                                    // t, metres along the unit beam
  Eigen::Vector3d point = Eigen::Vector3d::Zero();       // X = o + t·d
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();      // n̂
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero(); // λ of X; all ≥ 0 inside the triangle
  double beam_plane_sine = 0.0;                          // |n̂ᵀd|
  double shape = 0.0;                                    // |n| / L_max²
};

// Intersects the beam (origin o, unit direction d) with the plane through P; all three in
// one frame. Fields beyond status/shape are set once the triangle is not degenerate.
FacetHit intersectBeamWithPlane(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                const std::array<Eigen::Vector3d, 3>& P,
                                const RangeFacetOptions& options = {});

// One corner of the facet: a feature and the IMU pose of its anchor frame.
struct FacetVertex {
  Eigen::Isometry3d T_WIa = Eigen::Isometry3d::Identity();
  InverseDepthFeature feature;
};

// Tangent-space Jacobians of the residual: observing pose [δp δθ], each vertex's anchor pose
// [δp δθ] and feature (α, β, ρ). Vertices sharing an anchor pose add their anchor Jacobians.
struct RangeFacetJacobians {
  Eigen::Matrix<double, 1, 6> observer;
  std::array<Eigen::Matrix<double, 1, 6>, 3> anchor;
  std::array<Eigen::RowVector3d, 3> feature;
};

// Residual r_meas − t for the LRF beam of the observing IMU pose T_WIk (camera T_WIk·T_IC,
// beam from T_CL in that camera). Writes residual, J and hit only for FacetStatus::kValid
// (hit is written whenever given, so a caller sees why a facet was refused).
FacetStatus rangeFacetResidual(double range_meas, const Eigen::Isometry3d& T_WIk,
                               const std::array<FacetVertex, 3>& vertices,
                               const Eigen::Isometry3d& T_IC, const LrfBeam& beam,
                               double* residual, RangeFacetJacobians* J = nullptr,
                               FacetHit* hit = nullptr, const RangeFacetOptions& options = {});

// The facet's planarity error of the paper's Fig. 8a: the true range minus the range to the
// plane through the true terrain points P_W (the three features' ground truth) along the
// beam (o_W, unit d_W). Empty when the facet is not valid.
std::optional<double> facetPlanarityError(double true_range, const Eigen::Vector3d& o_W,
                                          const Eigen::Vector3d& d_W,
                                          const std::array<Eigen::Vector3d, 3>& P_W,
                                          const RangeFacetOptions& options = {});

// Parameter blocks of a RangeFacetCostFunction: distinct poses first (the observing pose is
// block 0; each other anchor pose once, in first-use order), then the three features. Ceres
// forbids one block twice in a residual, and features of a facet often share an anchor.
struct RangeFacetBlocks {
  std::vector<PoseId> poses;       // poses[0] is the observing pose
  std::array<int, 3> anchor_block;  // index into poses of each vertex's anchor
};
RangeFacetBlocks rangeFacetBlocks(PoseId observer, const std::array<PoseId, 3>& anchors);

// Ceres wrapper, whitened by σ_LRF (m). Blocks: poses.size() poses (7 each, PoseManifold)
// then features 0, 1, 2 (3 each). Sizes are fixed at construction (SizedCostFunction cannot
// express the shared-anchor layouts). Evaluate returns false unless the facet is kValid.
class RangeFacetCostFunction final : public ceres::CostFunction {
 public:
  RangeFacetCostFunction(double range_meas, double sigma, const Eigen::Isometry3d& T_IC,
                         const LrfBeam& beam, const RangeFacetBlocks& blocks,
                         const RangeFacetOptions& options = {});
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  int numPoseBlocks() const { return num_poses_; }

 private:
  double range_meas_;
  double inv_sigma_;
  Eigen::Isometry3d T_IC_;
  LrfBeam beam_;
  std::array<int, 3> anchor_block_;
  int num_poses_;
  RangeFacetOptions options_;
};

}  // namespace sirvio

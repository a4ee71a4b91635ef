#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "backend_ekf/ekf_state.h"
#include "core/lrf_beam.h"
#include "core/pinhole_camera.h"
#include "core/types.h"

// xVIO's range-facet update (docs/ekf.md, "Range-facet update"): a Delaunay triangulation
// (cv::Subdiv2D) of the SLAM features observed in the frame, at their pixels; the triangle
// containing the LRF pixel (LrfBeam::pixel, with the reading) whose three corners are all
// features (none of Subdiv2D's virtual outer vertices); the range-facet model of
// factors/range_facet_factor.h, whitened by σ_LRF; a 1-DOF χ² gate; one update.
namespace sirvio {

struct FacetUpdateResult {
  enum class Outcome { kNoTriangle, kInvalidFacet, kGated, kAccepted } outcome =
      Outcome::kNoTriangle;
  double predicted_range = 0.0;  // the facet's range along the beam before the update
  std::array<uint64_t, 3> track_ids{};
};

// The three SLAM features (by track id) whose Delaunay triangle holds `pixel`; false when no
// triangle of real features contains it. obs are the frame's observations (normalized).
bool facetContaining(const std::vector<Observation>& obs, const PinholeCamera& camera,
                     const Eigen::Vector2d& pixel, std::array<uint64_t, 3>* track_ids);

FacetUpdateResult rangeFacetUpdate(EkfState* state, const std::vector<Observation>& obs,
                                   int64_t observer_ns, double range, double sigma_range,
                                   const PinholeCamera& camera, const Eigen::Isometry3d& T_IC,
                                   const LrfBeam& beam, double gate_chi2, int iekf_iter);

}  // namespace sirvio

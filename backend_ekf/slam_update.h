#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "backend_ekf/ekf_state.h"
#include "core/types.h"

// The SLAM update (docs/ekf.md, "SLAM update"; paper eqs. EKF_measurement_function and
// EKF_SLAMupdate1): every SLAM feature observed in the frame, through the reprojection model
// of factors/reprojection_factor.h, rows whitened by σ_z = σ_px / f; a χ² gate per feature
// (2 DOF) on r (H P Hᵀ + σ_z² I)⁻¹ r; then one stacked (optionally iterated) update.
namespace sirvio {

struct SlamUpdateResult {
  int accepted = 0;
  int gated = 0;
  int invalid = 0;  // the model failed (point behind the camera or ρ < 0)
  std::vector<uint64_t> invalid_ids;  // the features whose model failed, before the update
};

// The whitened 2×dim() rows of feature track_id's observation z in clone observer_ns.
bool reprojectionRows(const EkfState& state, uint64_t track_id, const Eigen::Vector2d& z,
                      int64_t observer_ns, const Eigen::Isometry3d& T_IC, double sigma_z,
                      Eigen::Vector2d* r, Eigen::Matrix<double, 2, Eigen::Dynamic>* H);

// obs: observations of features in the state; those anchored at observer_ns carry no
// information beyond their initialization and are skipped.
SlamUpdateResult slamUpdate(EkfState* state, const std::vector<Observation>& obs,
                            int64_t observer_ns, const Eigen::Isometry3d& T_IC, double sigma_z,
                            double gate_chi2, int iekf_iter);

}  // namespace sirvio

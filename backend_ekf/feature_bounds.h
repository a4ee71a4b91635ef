#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "backend_ekf/ekf_state.h"

// The SLAM features the filter can no longer represent after an update (docs/ekf.md,
// "Divergence and dropped features"): an inverse depth outside [min_rho, max_rho], or a point
// behind the camera of clone camera_ns. As OpenVINS does, such a feature is removed from the
// state (marginalized) instead of declaring the whole filter diverged: one bad depth is a
// failure of that feature's linearization, not of the IMU state.
namespace sirvio {

struct OutOfBoundsFeature {
  uint64_t track_id = 0;
  std::string reason;
};

std::vector<OutOfBoundsFeature> featuresOutOfBounds(const EkfState& state, int64_t camera_ns,
                                                    const Eigen::Isometry3d& T_IC, double min_rho,
                                                    double max_rho);

}  // namespace sirvio

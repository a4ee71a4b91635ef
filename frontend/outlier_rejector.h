#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <random>
#include <vector>

#include "core/pinhole_camera.h"
#include "frontend/frontend_options.h"

// RANSAC rejection of tracks that break the epipolar geometry between two consecutive images.
// Without a rotation: a fundamental matrix (cv::findFundamentalMat, USAC_ACCURATE: RANSAC with
// local optimisation, which keeps more true inliers at a 0.3 px threshold) on undistorted
// pixels. With the camera rotation from the IMU: the rotation is removed and only the
// translation direction t remains, fixed by two points (t ⟂ x_curr × R x_prev for each);
// a point whose derotated motion is below the threshold fits any t and is kept. In both cases
// the inlier test is the distance to the epipolar line, in pixels.
namespace sirvio {

class OutlierRejector {
 public:
  OutlierRejector(const FrontendOptions& options, const PinholeCamera& camera);

  // xy_prev[i] and xy_curr[i]: normalized undistorted coordinates of track i in the previous
  // and the current image. R_prev_curr rotates current-camera vectors into the previous
  // camera frame. Returns one flag per track, true for an inlier; with fewer points than a
  // model needs, every track is kept.
  std::vector<bool> inliers(const std::vector<Eigen::Vector2d>& xy_prev,
                            const std::vector<Eigen::Vector2d>& xy_curr,
                            const std::optional<Eigen::Quaterniond>& R_prev_curr = {});

 private:
  std::vector<bool> fundamental(const std::vector<Eigen::Vector2d>& xy_prev,
                                const std::vector<Eigen::Vector2d>& xy_curr) const;
  std::vector<bool> translationOnly(const std::vector<Eigen::Vector2d>& xy_prev,
                                    const std::vector<Eigen::Vector2d>& xy_curr,
                                    const Eigen::Matrix3d& R_prev_curr);

  FrontendOptions options_;
  PinholeCamera camera_;
  double focal_;  // pixels per normalized unit, to express thresholds in pixels
  std::mt19937_64 rng_;
};

}  // namespace sirvio

#include "frontend/outlier_rejector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

namespace sirvio {
namespace {

constexpr int kMaxIterations = 1000;

int ransacIterations(double confidence, double inlier_ratio, int sample_size) {
  const double good = std::pow(std::clamp(inlier_ratio, 1e-6, 1.0), sample_size);
  if (good >= 1.0 - 1e-12) return 1;
  const double n = std::log(1.0 - confidence) / std::log(1.0 - good);
  return static_cast<int>(std::min<double>(std::ceil(n), kMaxIterations));
}

}  // namespace

OutlierRejector::OutlierRejector(const FrontendOptions& options, const PinholeCamera& camera)
    : options_(options),
      camera_(camera),
      focal_(0.5 * (camera.fx() + camera.fy())),
      rng_(options.ransac_seed) {}

std::vector<bool> OutlierRejector::inliers(const std::vector<Eigen::Vector2d>& xy_prev,
                                           const std::vector<Eigen::Vector2d>& xy_curr,
                                           const std::optional<Eigen::Quaterniond>& R_prev_curr) {
  if (R_prev_curr) return translationOnly(xy_prev, xy_curr, R_prev_curr->toRotationMatrix());
  return fundamental(xy_prev, xy_curr);
}

std::vector<bool> OutlierRejector::fundamental(const std::vector<Eigen::Vector2d>& xy_prev,
                                               const std::vector<Eigen::Vector2d>& xy_curr) const {
  const size_t n = xy_prev.size();
  std::vector<bool> keep(n, true);
  // The 8-point model needs 8 correspondences; below that RANSAC cannot vote anything out.
  if (n < 8) return keep;
  std::vector<cv::Point2f> a(n), b(n);
  for (size_t i = 0; i < n; ++i) {
    // Undistorted pixels: the pinhole part of the camera applied to normalized coordinates.
    a[i] = cv::Point2f(camera_.fx() * xy_prev[i].x() + camera_.cx(),
                       camera_.fy() * xy_prev[i].y() + camera_.cy());
    b[i] = cv::Point2f(camera_.fx() * xy_curr[i].x() + camera_.cx(),
                       camera_.fy() * xy_curr[i].y() + camera_.cy());
  }
  std::vector<uchar> mask;
  const cv::Mat F = cv::findFundamentalMat(a, b, cv::USAC_ACCURATE, options_.ransac_threshold_px,
                                           options_.ransac_confidence, mask);
  if (F.empty() || mask.size() != n) return keep;
  for (size_t i = 0; i < n; ++i) keep[i] = mask[i] != 0;
  return keep;
}

std::vector<bool> OutlierRejector::translationOnly(const std::vector<Eigen::Vector2d>& xy_prev,
                                                   const std::vector<Eigen::Vector2d>& xy_curr,
                                                   const Eigen::Matrix3d& R_prev_curr) {
  const size_t n = xy_prev.size();
  std::vector<bool> keep(n, true);
  const double thr = options_.ransac_threshold_px / focal_;  // in normalized units
  // r: the previous bearing seen from the current camera's orientation; b: current bearing.
  std::vector<Eigen::Vector3d> r(n), b(n), normal(n);
  std::vector<size_t> moving;
  for (size_t i = 0; i < n; ++i) {
    r[i] = R_prev_curr.transpose() * xy_prev[i].homogeneous();
    b[i] = xy_curr[i].homogeneous();
    normal[i] = b[i].cross(r[i]);  // t lies in the plane of b and r: t · normal = 0
    const bool in_front = r[i].z() > 1e-9;
    if (!in_front || (r[i].hnormalized() - xy_curr[i]).norm() >= thr) moving.push_back(i);
  }
  if (moving.size() < 2) return keep;

  // Distance of the current point to the epipolar line through the derotated previous point.
  auto distance = [&](const Eigen::Vector3d& t, size_t i) {
    const Eigen::Vector3d line = t.cross(r[i]);
    const double norm = std::hypot(line.x(), line.y());
    if (norm < 1e-15) return 0.0;  // the point sits on the epipole: any motion fits
    return std::abs(line.dot(b[i])) / norm;
  };

  std::uniform_int_distribution<size_t> pick(0, moving.size() - 1);
  std::vector<bool> best;
  size_t best_count = 0;
  int needed = kMaxIterations;
  for (int it = 0; it < needed; ++it) {
    const size_t i = moving[pick(rng_)], j = moving[pick(rng_)];
    if (i == j) continue;
    Eigen::Vector3d t = normal[i].cross(normal[j]);
    if (t.norm() < 1e-12) continue;
    t.normalize();
    std::vector<bool> in(moving.size(), false);
    size_t count = 0;
    for (size_t k = 0; k < moving.size(); ++k)
      if (distance(t, moving[k]) < thr) in[k] = true, ++count;
    if (count > best_count) {
      best_count = count;
      best = std::move(in);
      needed = ransacIterations(options_.ransac_confidence,
                                static_cast<double>(count) / moving.size(), 2);
    }
  }
  if (best.empty()) return keep;
  for (size_t k = 0; k < moving.size(); ++k) keep[moving[k]] = best[k];
  return keep;
}

}  // namespace sirvio

#include "frontend/min_eigen_score.h"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace sirvio {

bool spatialGradientMatrix(const cv::Mat& image, const Eigen::Vector2d& px, int window,
                           Eigen::Matrix2d* G) {
  if (image.empty() || image.type() != CV_8UC1)
    throw Error("minEigenScore: expected a non-empty 8-bit grey image");
  if (window < 1 || window % 2 != 1) throw Error("minEigenScore: window must be odd");
  if (!px.allFinite()) return false;
  const int half = window / 2;
  const int cx = static_cast<int>(std::lround(px.x()));
  const int cy = static_cast<int>(std::lround(px.y()));
  // The window plus one pixel each side, so that every Sobel tap reads a real pixel.
  const cv::Rect roi(cx - half - 1, cy - half - 1, window + 2, window + 2);
  if (roi.x < 0 || roi.y < 0 || roi.x + roi.width > image.cols ||
      roi.y + roi.height > image.rows)
    return false;
  const cv::Mat patch = image(roi).clone();
  cv::Mat dx, dy;
  cv::Sobel(patch, dx, CV_64F, 1, 0, 3, 1.0 / 8.0);
  cv::Sobel(patch, dy, CV_64F, 0, 1, 3, 1.0 / 8.0);
  double gxx = 0.0, gxy = 0.0, gyy = 0.0;
  for (int r = 1; r <= window; ++r) {
    const double* ix = dx.ptr<double>(r);
    const double* iy = dy.ptr<double>(r);
    for (int c = 1; c <= window; ++c) {
      gxx += ix[c] * ix[c];
      gxy += ix[c] * iy[c];
      gyy += iy[c] * iy[c];
    }
  }
  *G << gxx, gxy, gxy, gyy;
  return true;
}

double minEigenScore(const cv::Mat& image, const Eigen::Vector2d& px, int window) {
  Eigen::Matrix2d G;
  if (!spatialGradientMatrix(image, px, window, &G))
    return std::numeric_limits<double>::quiet_NaN();
  // Closed-form smaller eigenvalue of a symmetric 2×2 matrix.
  const double mean = 0.5 * (G(0, 0) + G(1, 1));
  const double half_diff = 0.5 * (G(0, 0) - G(1, 1));
  return mean - std::sqrt(half_diff * half_diff + G(0, 1) * G(0, 1));
}

}  // namespace sirvio

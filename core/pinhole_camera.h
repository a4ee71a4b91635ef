#pragma once

#include <Eigen/Core>

namespace sirvio {

// Radial-tangential (plumb bob) distortion, as EuRoC's cam0/sensor.yaml: [k1, k2, p1, p2].
struct RadTanDistortion {
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0;
  bool isZero() const { return k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0; }
};

// Pinhole camera with optional radial-tangential distortion. Pixel centres sit at integer
// coordinates (OpenCV's convention). "Normalized" coordinates are undistorted: x = X/Z,
// y = Y/Z of a point in the camera frame C (x right, y down, z along the optical axis).
class PinholeCamera {
 public:
  PinholeCamera(int width, int height, double fx, double fy, double cx, double cy,
                RadTanDistortion distortion = {});

  // Square pixels, principal point at (width/2, height/2) so that the optical axis (the
  // aligned LRF beam) falls on a whole pixel; fx from the horizontal field of view.
  static PinholeCamera fromHorizontalFov(int width, int height, double horizontal_fov_rad);

  int width() const { return width_; }
  int height() const { return height_; }
  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  const RadTanDistortion& distortion() const { return distortion_; }
  double horizontalFov() const;

  // Point in C to pixel. Returns false (and leaves uv untouched) for z <= 0.
  // J_uv_pC, when given, is ∂uv/∂p_C (2×3), including distortion.
  bool project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* J_uv_pC = nullptr) const;

  // Normalized (undistorted) coordinates to pixel, applying distortion; J is ∂uv/∂xy.
  Eigen::Vector2d normalizedToPixel(const Eigen::Vector2d& xy,
                                    Eigen::Matrix2d* J_uv_xy = nullptr) const;
  // Pixel to normalized (undistorted) coordinates; distortion is inverted by Gauss-Newton.
  Eigen::Vector2d pixelToNormalized(const Eigen::Vector2d& uv) const;

  // Bearing [x, y, 1] through a pixel.
  Eigen::Vector3d unproject(const Eigen::Vector2d& uv) const;

  // Distortion alone, on normalized coordinates; J is ∂distorted/∂undistorted.
  Eigen::Vector2d distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* J = nullptr) const;
  Eigen::Vector2d undistort(const Eigen::Vector2d& xy_distorted) const;

  // True when uv lies at least `border` pixels inside the image.
  bool isInImage(const Eigen::Vector2d& uv, double border = 0.0) const;

 private:
  int width_, height_;
  double fx_, fy_, cx_, cy_;
  RadTanDistortion distortion_;
};

}  // namespace sirvio

#include "core/pinhole_camera.h"

#include <Eigen/LU>
#include <cmath>
#include <string>

#include "core/error.h"

namespace sirvio {

PinholeCamera::PinholeCamera(int width, int height, double fx, double fy, double cx, double cy,
                             RadTanDistortion distortion)
    : width_(width), height_(height), fx_(fx), fy_(fy), cx_(cx), cy_(cy),
      distortion_(distortion) {
  if (width <= 0 || height <= 0)
    throw Error("camera resolution must be positive, got " + std::to_string(width) + "x" +
                std::to_string(height));
  if (!(fx > 0.0) || !(fy > 0.0) || !std::isfinite(fx) || !std::isfinite(fy))
    throw Error("camera focal lengths must be positive and finite");
  if (!std::isfinite(cx) || !std::isfinite(cy))
    throw Error("camera principal point must be finite");
}

PinholeCamera PinholeCamera::fromHorizontalFov(int width, int height, double horizontal_fov_rad) {
  if (!(horizontal_fov_rad > 0.0 && horizontal_fov_rad < M_PI))
    throw Error("horizontal field of view must lie in (0, 180) degrees");
  const double f = 0.5 * width / std::tan(0.5 * horizontal_fov_rad);
  return PinholeCamera(width, height, f, f, 0.5 * width, 0.5 * height);
}

double PinholeCamera::horizontalFov() const { return 2.0 * std::atan(0.5 * width_ / fx_); }

Eigen::Vector2d PinholeCamera::distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* J) const {
  const auto& d = distortion_;
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + d.k1 * r2 + d.k2 * r2 * r2;
  const Eigen::Vector2d out(x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x),
                            y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y);
  if (J) {
    const double dradial_dr2 = d.k1 + 2.0 * d.k2 * r2;
    (*J)(0, 0) = radial + x * dradial_dr2 * 2.0 * x + 2.0 * d.p1 * y + d.p2 * 6.0 * x;
    (*J)(0, 1) = x * dradial_dr2 * 2.0 * y + 2.0 * d.p1 * x + d.p2 * 2.0 * y;
    (*J)(1, 0) = y * dradial_dr2 * 2.0 * x + d.p1 * 2.0 * x + 2.0 * d.p2 * y;
    (*J)(1, 1) = radial + y * dradial_dr2 * 2.0 * y + d.p1 * 6.0 * y + 2.0 * d.p2 * x;
  }
  return out;
}

Eigen::Vector2d PinholeCamera::undistort(const Eigen::Vector2d& xy_distorted) const {
  if (distortion_.isZero()) return xy_distorted;
  // Gauss-Newton on distort(xy) = xy_distorted from the distorted point; converges in a few
  // steps for the mild distortion of real lenses.
  Eigen::Vector2d xy = xy_distorted;
  for (int i = 0; i < 20; ++i) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d r = distort(xy, &J) - xy_distorted;
    const Eigen::Vector2d step = J.lu().solve(r);
    xy -= step;
    if (step.squaredNorm() < 1e-28) break;
  }
  return xy;
}

Eigen::Vector2d PinholeCamera::normalizedToPixel(const Eigen::Vector2d& xy,
                                                 Eigen::Matrix2d* J_uv_xy) const {
  Eigen::Matrix2d J_d;
  const Eigen::Vector2d xd = distort(xy, J_uv_xy ? &J_d : nullptr);
  if (J_uv_xy) {
    *J_uv_xy = J_d;
    J_uv_xy->row(0) *= fx_;
    J_uv_xy->row(1) *= fy_;
  }
  return Eigen::Vector2d(fx_ * xd.x() + cx_, fy_ * xd.y() + cy_);
}

Eigen::Vector2d PinholeCamera::pixelToNormalized(const Eigen::Vector2d& uv) const {
  return undistort(Eigen::Vector2d((uv.x() - cx_) / fx_, (uv.y() - cy_) / fy_));
}

bool PinholeCamera::project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
                            Eigen::Matrix<double, 2, 3>* J_uv_pC) const {
  if (!(p_C.z() > 0.0)) return false;
  const double inv_z = 1.0 / p_C.z();
  const Eigen::Vector2d xy(p_C.x() * inv_z, p_C.y() * inv_z);
  Eigen::Matrix2d J_uv_xy;
  *uv = normalizedToPixel(xy, J_uv_pC ? &J_uv_xy : nullptr);
  if (J_uv_pC) {
    Eigen::Matrix<double, 2, 3> J_xy_p;
    J_xy_p << inv_z, 0.0, -xy.x() * inv_z,
              0.0, inv_z, -xy.y() * inv_z;
    *J_uv_pC = J_uv_xy * J_xy_p;
  }
  return true;
}

Eigen::Vector3d PinholeCamera::unproject(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d xy = pixelToNormalized(uv);
  return Eigen::Vector3d(xy.x(), xy.y(), 1.0);
}

bool PinholeCamera::isInImage(const Eigen::Vector2d& uv, double border) const {
  return uv.x() >= border && uv.y() >= border && uv.x() <= width_ - 1.0 - border &&
         uv.y() <= height_ - 1.0 - border;
}

}  // namespace sirvio

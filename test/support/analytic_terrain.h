#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <optional>

#include "sim/terrain/terrain.h"

// Analytic terrains for the sim tests: exact heights and ray hits to check the sensor models
// against, independent of the procedural terrain library.
namespace sirvio::sim::testing {

// The plane z = z0 + gx·x + gy·y over a square of side `size` centred on the origin.
class PlaneTerrain : public Terrain {
 public:
  PlaneTerrain(double z0, double gx = 0.0, double gy = 0.0, double size = 100000.0)
      : z0_(z0), gx_(gx), gy_(gy), half_(0.5 * size) {}

  double height(double x, double y) const override {
    x = std::clamp(x, -half_, half_);
    y = std::clamp(y, -half_, half_);
    return z0_ + gx_ * x + gy_ * y;
  }
  Eigen::Vector3d normal(double, double) const override {
    return Eigen::Vector3d(-gx_, -gy_, 1.0).normalized();
  }
  std::optional<TerrainHit> intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                      double max_distance) const override {
    const double f0 = o.z() - z0_ - gx_ * o.x() - gy_ * o.y();
    const double df = d.z() - gx_ * d.x() - gy_ * d.y();
    if (f0 <= 0.0 || df >= 0.0) return std::nullopt;
    const double s = -f0 / df;
    if (s > max_distance) return std::nullopt;
    return TerrainHit{o + s * d, normal(0, 0), s};
  }
  Eigen::AlignedBox2d bounds() const override {
    return Eigen::AlignedBox2d(Eigen::Vector2d(-half_, -half_), Eigen::Vector2d(half_, half_));
  }
  double minHeight() const override {
    return z0_ - (std::abs(gx_) + std::abs(gy_)) * half_;
  }
  double maxHeight() const override {
    return z0_ + (std::abs(gx_) + std::abs(gy_)) * half_;
  }

 private:
  double z0_, gx_, gy_, half_;
};

// A vertical wall at x = x0: height `low` for x < x0 and `high` for x >= x0.
class StepTerrain : public Terrain {
 public:
  StepTerrain(double x0, double low, double high, double size = 100000.0)
      : x0_(x0), low_(low), high_(high), half_(0.5 * size) {}

  double height(double x, double) const override { return x < x0_ ? low_ : high_; }
  Eigen::Vector3d normal(double, double) const override { return Eigen::Vector3d::UnitZ(); }
  std::optional<TerrainHit> intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                      double max_distance) const override {
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
    const auto consider = [&](double s, const Eigen::Vector3d& normal) {
      if (s > 0.0 && s < best) {
        best = s;
        n = normal;
      }
    };
    if (d.z() != 0.0) {
      const double s_low = (low_ - o.z()) / d.z();
      if (o.x() + s_low * d.x() < x0_) consider(s_low, Eigen::Vector3d::UnitZ());
      const double s_high = (high_ - o.z()) / d.z();
      if (o.x() + s_high * d.x() >= x0_) consider(s_high, Eigen::Vector3d::UnitZ());
    }
    if (d.x() != 0.0) {
      const double s_wall = (x0_ - o.x()) / d.x();
      const double z = o.z() + s_wall * d.z();
      if (z >= low_ && z <= high_) consider(s_wall, Eigen::Vector3d(d.x() > 0 ? -1 : 1, 0, 0));
    }
    if (!(best <= max_distance)) return std::nullopt;
    return TerrainHit{o + best * d, n, best};
  }
  Eigen::AlignedBox2d bounds() const override {
    return Eigen::AlignedBox2d(Eigen::Vector2d(-half_, -half_), Eigen::Vector2d(half_, half_));
  }
  double minHeight() const override { return std::min(low_, high_); }
  double maxHeight() const override { return std::max(low_, high_); }

 private:
  double x0_, low_, high_, half_;
};

}  // namespace sirvio::sim::testing

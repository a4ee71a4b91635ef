#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <vector>

#include "sim/terrain/terrain.h"

namespace sirvio::sim {

// Relief added on top of a heightfield's bilinear surface, evaluated on the fly (the canyon's
// sub-grid octaves). Every query names the finest wavelength it needs; bounds are for that
// band, so that ray casting can skip space safely.
class HeightDetail {
 public:
  virtual ~HeightDetail() = default;
  // Detail height and gradient at (x, y) with octaves of wavelength >= min_wavelength.
  virtual double evaluate(double x, double y, double min_wavelength,
                          Eigen::Vector2d* gradient) const = 0;
  // evaluate() for n points, each with its own band (a mesh patch's vertices):
  // h[i], and the gradient in (gx[i], gy[i]).
  virtual void evaluateBatch(const double* x, const double* y, const double* min_wavelength,
                             double* h, double* gx, double* gy, int n) const {
    for (int i = 0; i < n; ++i) {
      Eigen::Vector2d g;
      h[i] = evaluate(x[i], y[i], min_wavelength[i], &g);
      gx[i] = g.x();
      gy[i] = g.y();
    }
  }
  // |evaluate()| <= amplitudeBound(), |gradient| <= gradientBound() for that band.
  virtual double amplitudeBound(double min_wavelength) const = 0;
  virtual double gradientBound(double min_wavelength) const = 0;
  // The finest wavelength the detail holds (queries for finer ones change nothing).
  virtual double finestWavelength() const = 0;
};

// A regular grid of height posts, bilinear between posts, plus optional HeightDetail. Ray
// intersection descends a min-max quadtree over the cells; inside a cell without detail the
// bilinear patch is met exactly (a quadratic in the ray parameter), with detail the ray
// enters the patch's detail envelope exactly and then steps by the Lipschitz bound, which
// cannot pass a root, to within `tolerance` of the surface.
class Heightfield : public Terrain {
 public:
  // Posts (i, j) at (x0 + i·spacing, y0 + j·spacing), heights row-major with i fastest.
  Heightfield(int nx, int ny, double x0, double y0, double spacing, std::vector<float> heights,
              std::shared_ptr<const HeightDetail> detail = nullptr);

  double height(double x, double y) const override;
  Eigen::Vector3d normal(double x, double y) const override;
  std::optional<TerrainHit> intersect(const Eigen::Vector3d& origin,
                                      const Eigen::Vector3d& direction,
                                      double max_distance) const override;
  std::optional<TerrainHit> intersectAtScale(const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& direction,
                                             double max_distance,
                                             double footprint_per_metre) const override;
  Eigen::Vector3d normalAtScale(double x, double y, double footprint) const override;
  SurfaceSample surfaceAtScale(double x, double y, double footprint) const override;
  void surfacesAtScale(const double* x, const double* y, const double* footprint,
                       SurfaceSample* out, int n) const override;
  double coarseHeight(double x, double y) const override { return gridHeight(x, y); }
  void heightRange(const Eigen::AlignedBox2d& box, double* lo, double* hi) const override;
  Eigen::AlignedBox2d bounds() const override;
  double minHeight() const override { return min_height_; }
  double maxHeight() const override { return max_height_; }

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double spacing() const { return spacing_; }
  float post(int i, int j) const { return heights_[static_cast<size_t>(j) * nx_ + i]; }
  const HeightDetail* detail() const { return detail_.get(); }

  // Height and gradient of the bilinear grid alone (no detail).
  double gridHeight(double x, double y, Eigen::Vector2d* gradient = nullptr) const;

 private:
  struct Ray;
  double evalHeight(double x, double y, double min_wavelength, Eigen::Vector2d* grad) const;
  std::optional<TerrainHit> cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                 double max_distance, double footprint_per_metre,
                                 double tolerance) const;
  bool traverse(const Ray& ray, int level, int ci, int cj, double s_in, double s_out,
                double* s_hit) const;
  bool hitCell(const Ray& ray, int ci, int cj, double s_in, double s_out, double* s_hit) const;
  double minWavelengthAt(const Ray& ray, double s) const;
  double geometryWavelength(double footprint) const;
  Eigen::Vector2d smoothGridGradient(double x, double y) const;
  void buildPyramid();

  int nx_, ny_;
  double x0_, y0_, spacing_;
  std::vector<float> heights_;
  std::shared_ptr<const HeightDetail> detail_;
  // Level k holds the min and max of the bilinear surface over blocks of 2^k × 2^k cells.
  struct Level {
    int w = 0, h = 0;
    std::vector<float> lo, hi;
  };
  std::vector<Level> levels_;
  double min_height_ = 0.0, max_height_ = 0.0;
};

}  // namespace sirvio::sim

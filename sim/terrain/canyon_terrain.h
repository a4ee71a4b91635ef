#pragma once

#include <memory>
#include <vector>

#include "sim/terrain/canyon_detail_kernel.h"
#include "sim/terrain/heightfield.h"
#include "sim/terrain/terrain_options.h"

namespace sirvio::sim {

// Sub-grid relief of the canyon terrain: octaves of rotated value noise from twice the grid
// spacing down to options.detail_min_wavelength_m, amplitude halving with wavelength (a
// self-affine surface of constant slope per octave). An octave fades in over one octave of
// min_wavelength, so a renderer's band limit moves smoothly with distance.
class CanyonDetail : public HeightDetail {
 public:
  CanyonDetail(double first_wavelength, double first_amplitude, double finest_wavelength,
               uint64_t seed);

  double evaluate(double x, double y, double min_wavelength,
                  Eigen::Vector2d* gradient) const override;
  void evaluateBatch(const double* x, const double* y, const double* min_wavelength, double* h,
                     double* gx, double* gy, int n) const override;
  double amplitudeBound(double min_wavelength) const override;
  double gradientBound(double min_wavelength) const override;
  double finestWavelength() const override { return octaves_.back().wavelength; }

 private:
  int activeOctaves(double min_wavelength) const;

  struct Octave {
    double wavelength, log_wavelength, amplitude;
    Eigen::Matrix2d R;  // rotation of the lattice against the grid
    Eigen::Matrix2d R_scaled;     // R / wavelength: world to lattice coordinates
    Eigen::Matrix2d to_gradient;  // amplitude / wavelength · Rᵀ: lattice to world gradient
    Eigen::Vector2d offset;
    uint32_t seed;
  };
  std::vector<Octave> octaves_;
  std::vector<canyon_detail_kernel::Octave> kernel_octaves_;  // the same, as plain data
  std::vector<double> amplitude_sum_, gradient_sum_;  // over the first k octaves
};

// Heights of the procedural canyon on its grid (posts of options.grid_spacing_m over a
// square of options.size_m centred on the origin, row-major, x fastest): a Valles
// Marineris-like trough with side chasmata, walls from floor to plateau over
// canyon_wall_width_m, domain-warped into spurs and gullies, fBm roughness and a power-law
// crater population. Deterministic from options.seed.
std::vector<float> canyonHeights(const TerrainOptions& options, int* posts_per_side);

// The canyon heightfield with its sub-grid detail; throws sirvio::Error on bad options.
std::shared_ptr<const Heightfield> makeCanyonTerrain(const TerrainOptions& options);

}  // namespace sirvio::sim

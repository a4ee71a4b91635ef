#pragma once

#include <cstdint>

// CanyonDetail::evaluate() for a batch of points (a mesh patch's vertices) on plain data: no
// Eigen in this header or in canyon_detail_kernel.cc, so that file's AVX clones cannot meet
// Eigen's alignment ABI.
namespace sirvio::sim::canyon_detail_kernel {

struct Octave {
  double wavelength, log_wavelength, amplitude;
  double R_scaled[4];     // world to lattice, row-major 2x2 (R / wavelength)
  double offset[2];       // lattice offset
  double to_gradient[4];  // lattice to world gradient, row-major (amplitude / wavelength · Rᵀ)
  uint32_t seed;
};

// h[i], gx[i], gy[i]: detail height and gradient at (x[i], y[i]) with the octaves of
// wavelength > min_wavelength[i] (fading in over one octave, as CanyonDetail::evaluate), the
// same IEEE operations in the same order as the scalar code. Octaves run coarse to fine.
void evaluate(const Octave* octaves, int count, const double* x, const double* y,
              const double* min_wavelength, double* h, double* gx, double* gy, int n);

}  // namespace sirvio::sim::canyon_detail_kernel

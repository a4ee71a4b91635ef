#pragma once

#include <cstdint>
#include <vector>

// The albedo's batch kernel (sim/render/albedo.h) on plain data: no Eigen in this header or in
// albedo_kernel.cc, so that file's AVX2 clones cannot meet Eigen's alignment ABI.
namespace sirvio::sim::albedo_kernel {

// Pixels per kernel call, one row of the default camera (fewer cost more per pixel): the
// scratch arrays live on the stack, 125 KB.
constexpr int kChunk = 640;

struct Octave {
  double to_lattice[4];  // world (x, y) to lattice (x, y): row-major 2x2, R / size
  float to_world[4];     // lattice axes back to world axes: row-major R^T
  float size;            // cell size, m
  float amp;             // patches: fBm amplitude 0.6^k
  float density;         // rocks: probability that a cell holds one
  uint32_t seed;
  bool tone;             // patches: the octave also feeds the large-scale tone
};

struct Params {
  float base, dust_contrast, rock_contrast, rock_shadow, crater_contrast, crater_density;
  float ripple_contrast, ripple_wavelength;
  float sun_x, sun_y;   // unit horizontal direction towards the sun
  float shadow_offset;  // rock shadow offset, in rock radii
  std::vector<Octave> patches, rocks, craters;  // patches coarse to fine
  uint32_t ripple_seeds[3];                     // crest direction, phase wander, patch mask
};

// out[i] = albedo at (x[i], y[i]) for footprint fp[i], n <= kChunk. Every pixel's value is a
// function of its own inputs only.
void evaluate(const Params& p, const double* x, const double* y, const double* fp, double* out,
              int n);

}  // namespace sirvio::sim::albedo_kernel

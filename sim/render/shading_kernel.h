#pragma once

// The renderer's per-pixel geometry (sim/render/terrain_renderer.cc) on plain arrays, so that
// shading_kernel.cc can be cloned for AVX-512 and AVX2 (as albedo_kernel.cc): each pixel's
// point on its own ray at the z-buffer's depth, its ground footprint and its Lambertian term.
namespace sirvio::sim::shading_kernel {

struct View {
  double R_WC[9];  // row-major
  double p_WC[3];
  double sun_W[3];
  double inv_fx, inv_sun_z;
};

// One image row, n pixels, drawn or not: where inv_z[i] ≤ 0 (nothing drawn) the outputs are
// meaningless and the caller drops them. Inputs: the normalized bearing [bx, by, 1] with
// b2 = |b|² and norm = |b|, the z-buffer's 1/z and interpolated normal. Outputs: the point's
// world x and y, its distance along the ray, its footprint and max(0, n·sun) / sun_z.
// Bit-identical between the clones and to the same expressions in Eigen on 3-vectors.
void shadeRow(const View& view, const double* bx, const double* by, const double* b2,
              const double* norm, const double* inv_z, const float* nx, const float* ny,
              const float* nz, double* x, double* y, double* distance, double* footprint,
              double* lambert, int n);

}  // namespace sirvio::sim::shading_kernel

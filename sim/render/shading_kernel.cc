// Compiled with -ffp-contract=off (no FMA in any clone, for the same bits with and without
// FMA hardware, as albedo_kernel.cc), -fno-math-errno and -fno-trapping-math (sqrt and the
// selects below then if-convert, so the loop vectorizes; neither changes a value):
// sim/render/CMakeLists.txt.

#include "sim/render/shading_kernel.h"

namespace sirvio::sim::shading_kernel {

// Every sum is taken in the order Eigen takes it (below) and every operation is an IEEE one
// (no reciprocal estimates), so the vectorized clones give the bits of the Eigen expressions
// the renderer had (test/sim/render/shading_kernel_test.cc). The loop has no branch.
__attribute__((target_clones("avx512f", "avx2", "default"))) void shadeRow(
    const View& view, const double* __restrict bx, const double* __restrict by,
    const double* __restrict b2, const double* __restrict norm, const double* __restrict inv_z,
    const float* __restrict nx, const float* __restrict ny, const float* __restrict nz,
    double* __restrict x, double* __restrict y, double* __restrict distance,
    double* __restrict footprint, double* __restrict lambert, int n) {
  // Locals, so that no store in the loop can be taken to change them.
  double R[9], p[3], sun_W[3];
  for (int k = 0; k < 9; ++k) R[k] = view.R_WC[k];
  for (int k = 0; k < 3; ++k) {
    p[k] = view.p_WC[k];
    sun_W[k] = view.sun_W[k];
  }
  const double inv_fx = view.inv_fx, inv_sun_z = view.inv_sun_z;
  for (int i = 0; i < n; ++i) {
    // d_W = R_WC b / |b| with b = [bx, by, 1]. Eigen 3.4's 3×3 product (SSE2) sums rows 0
    // and 1 left to right and row 2 as a0 + (a1 + a2); the test holds the kernel to it.
    const double d0 = (R[0] * bx[i] + R[1] * by[i] + R[2] * 1.0) / norm[i];
    const double d1 = (R[3] * bx[i] + R[4] * by[i] + R[5] * 1.0) / norm[i];
    const double d2 = (R[6] * bx[i] + (R[7] * by[i] + R[8] * 1.0)) / norm[i];
    const double s = norm[i] / inv_z[i];
    distance[i] = s;
    x[i] = p[0] + s * d0;
    y[i] = p[1] + s * d1;
    // The unit normal, as Eigen's normalized(): unchanged when its norm is 0.
    double n0 = nx[i], n1 = ny[i], n2 = nz[i];
    const double n_sq = n0 * n0 + n1 * n1 + n2 * n2;
    const double n_len = __builtin_sqrt(n_sq > 0.0 ? n_sq : 1.0);
    n0 /= n_len;
    n1 /= n_len;
    n2 /= n_len;
    // A pixel subtends about cos²θ / fx radians at angle θ off the axis (|b|² = 1 / cos²θ);
    // its footprint on the ground stretches as the surface turns away from the ray.
    const double incidence = __builtin_fabs(n0 * d0 + n1 * d1 + n2 * d2);
    footprint[i] = s * inv_fx / b2[i] / (incidence < 0.2 ? 0.2 : incidence);
    // Lambertian, normalized so that level ground under the sun has radiance = albedo.
    const double sun = n0 * sun_W[0] + n1 * sun_W[1] + n2 * sun_W[2];
    lambert[i] = (0.0 < sun ? sun : 0.0) * inv_sun_z;
  }
}

}  // namespace sirvio::sim::shading_kernel

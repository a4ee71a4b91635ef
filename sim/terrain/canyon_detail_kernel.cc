// Before every include, so that inline functions of the headers get it too: no FMA
// contraction in any clone, so that the clones and the scalar CanyonDetail::evaluate round
// alike.
#pragma GCC optimize("fp-contract=off")
// Vector arguments and returns never cross a call (all helpers are inlined, internal).
#pragma GCC diagnostic ignored "-Wpsabi"

#include "sim/terrain/canyon_detail_kernel.h"

#include <algorithm>
#include <cmath>

#include "sim/terrain/value_noise.h"

namespace sirvio::sim::canyon_detail_kernel {
namespace {

constexpr int kLanes = 8;
using D = double __attribute__((vector_size(8 * kLanes)));
using I = int32_t __attribute__((vector_size(4 * kLanes)));
using U = uint32_t __attribute__((vector_size(4 * kLanes)));

[[gnu::always_inline]] inline D toD(const I& v) { return __builtin_convertvector(v, D); }

// 2·unit(h) − 1 as noise::signedUnit: (h >> 8) < 2^24 converts exactly.
[[gnu::always_inline]] inline D signedUnit(const U& h) {
  return 2.0 * (toD((I)(h >> 8)) * (1.0 / 16777216.0)) - 1.0;
}

// One octave of noise::value() on kLanes points, added with weight w.
[[gnu::always_inline]] inline void addOctave(const Octave& o, const D& px, const D& py,
                                             const D& w, D& h, D& gx, D& gy) {
  const D qx = o.R_scaled[0] * px + o.R_scaled[1] * py + o.offset[0];
  const D qy = o.R_scaled[2] * px + o.R_scaled[3] * py + o.offset[1];
  // floor through int32 and a correction (|q| stays far below 2^31 cells).
  I ix = __builtin_convertvector(qx, I), iy = __builtin_convertvector(qy, I);
  ix += __builtin_convertvector(qx < toD(ix), I);
  iy += __builtin_convertvector(qy < toD(iy), I);
  const D u = qx - toD(ix), v = qy - toD(iy);
  const D su = u * u * u * (u * (u * 6.0 - 15.0) + 10.0);
  const D sv = v * v * v * (v * (v * 6.0 - 15.0) + 10.0);
  const D du = 30.0 * u * u * (u * (u - 2.0) + 1.0);
  const D dv = 30.0 * v * v * (v * (v - 2.0) + 1.0);
  const D a = signedUnit(noise::hashLanes<U>(ix, iy, o.seed));
  const D b = signedUnit(noise::hashLanes<U>(ix + 1, iy, o.seed));
  const D c = signedUnit(noise::hashLanes<U>(ix, iy + 1, o.seed));
  const D d = signedUnit(noise::hashLanes<U>(ix + 1, iy + 1, o.seed));
  const D k1 = b - a, k2 = c - a, k3 = a - b - c + d;
  const D value = a + k1 * su + k2 * sv + k3 * su * sv;
  const D dx = du * (k1 + k3 * sv), dy = dv * (k2 + k3 * su);
  h += w * o.amplitude * value;
  gx += w * (o.to_gradient[0] * dx + o.to_gradient[1] * dy);
  gy += w * (o.to_gradient[2] * dx + o.to_gradient[3] * dy);
}

}  // namespace

__attribute__((target_clones("avx512f", "avx2", "default"))) void evaluate(
    const Octave* octaves, int count, const double* x, const double* y,
    const double* min_wavelength, double* h, double* gx, double* gy, int n) {
  for (int i0 = 0; i0 < n; i0 += kLanes) {
    const int lanes = std::min(kLanes, n - i0);
    D px{}, py{}, H{}, GX{}, GY{};
    double m[kLanes];
    for (int l = 0; l < kLanes; ++l) {
      // Padding lanes repeat the last point, so they stay in range and cost nothing extra.
      const int i = i0 + std::min(l, lanes - 1);
      px[l] = x[i];
      py[l] = y[i];
      m[l] = min_wavelength[i];
    }
    for (int k = 0; k < count; ++k) {
      const Octave& o = octaves[k];
      // Weights in scalar, as CanyonDetail::evaluate: 0 below the band, 1 from twice it on,
      // log2 between (one point takes a logarithm in at most one octave).
      D w{};
      bool any = false;
      for (int l = 0; l < kLanes; ++l) {
        if (o.wavelength <= m[l]) continue;
        w[l] = o.wavelength >= 2.0 * m[l] ? 1.0 : std::log2(o.wavelength / m[l]);
        any = true;
      }
      if (!any) break;  // octaves run coarse to fine: every finer one is out of band too
      addOctave(o, px, py, w, H, GX, GY);
    }
    for (int l = 0; l < lanes; ++l) {
      h[i0 + l] = H[l];
      gx[i0 + l] = GX[l];
      gy[i0 + l] = GY[l];
    }
  }
}

}  // namespace sirvio::sim::canyon_detail_kernel

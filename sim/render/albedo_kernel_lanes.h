// The albedo kernel on vectors of kLanes pixels, included by albedo_kernel.cc once per lane
// count, each time inside its own namespace that defines kLanes and any(): not a standalone
// header. Lane counts give the same bits (lane-wise operations only).

constexpr int kVectors = kChunk / kLanes;
static_assert(kChunk % kLanes == 0);

using F = float __attribute__((vector_size(4 * kLanes)));
using I = int32_t __attribute__((vector_size(4 * kLanes)));
using U = uint32_t __attribute__((vector_size(4 * kLanes)));
using D = double __attribute__((vector_size(8 * kLanes)));

[[gnu::always_inline]] inline F toF(const D& v) { return __builtin_convertvector(v, F); }
[[gnu::always_inline]] inline D toD(const F& v) { return __builtin_convertvector(v, D); }
[[gnu::always_inline]] inline F toF(const I& v) { return __builtin_convertvector(v, F); }
[[gnu::always_inline]] inline F splat(float v) { return F{} + v; }

[[gnu::always_inline]] inline F min(const F& a, const F& b) { return b < a ? b : a; }
[[gnu::always_inline]] inline F max(const F& a, const F& b) { return a < b ? b : a; }
[[gnu::always_inline]] inline F clamp(const F& v, float lo, float hi) {
  return min(max(v, splat(lo)), splat(hi));
}
// x where the pixel takes part (mask lane -1), else 0.
[[gnu::always_inline]] inline F where(const I& mask, const F& x) { return (F)(mask & (I)x); }

[[gnu::always_inline]] inline F smoothstep(const F& e0, const F& e1, const F& x) {
  const F t = clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// sqrt by the bit-level reciprocal square root estimate and two Newton steps: relative error
// below 5e-6, i.e. micrometres on rock distances and nothing visible on edge widths; no
// library call, so it stays in the vector. The floor 1e-20 keeps x = 0 finite (sqrt = 0).
[[gnu::always_inline]] inline F sqrtApprox(const F& x) {
  const F xs = max(x, splat(1e-20f));
  F y = (F)(0x5f3759df - ((I)xs >> 1));
  y = y * (1.5f - 0.5f * xs * y * y);
  y = y * (1.5f - 0.5f * xs * y * y);
  return x * y;
}

// sin(a) for |a| <= pi/2 by its Taylor polynomial to a^9: error below 4e-6, far under the
// ripples' 0.1 contrast.
[[gnu::always_inline]] inline F sinHalfTurn(const F& a) {
  const F a2 = a * a;
  return a * (1.0f + a2 * (-1.0f / 6.0f +
                           a2 * (1.0f / 120.0f + a2 * (-1.0f / 5040.0f + a2 * (1.0f / 362880.0f)))));
}

constexpr float kPi = 3.14159265358979f;

// floor through int32 and a correction: one vector conversion even on SSE2; valid while
// |q| < 2^31, i.e. cells above 2e-5 m over ±41 km. Returns the cell and the fraction in
// [0, 1], which float resolves to 2^-24 of a cell.
[[gnu::always_inline]] inline void floorLanes(const D& q, I& cell, F& fraction) {
  I i = __builtin_convertvector(q, I);
  i += __builtin_convertvector(q < __builtin_convertvector(i, D), I);  // -1 where truncated up
  cell = i;
  fraction = toF(q - __builtin_convertvector(i, D));
}

// sin(2 pi t) for any t: the turn is reduced in double (the ripple phase reaches ~2e4 turns),
// then folded onto |2 pi s| <= pi/2 with sin(pi - a) = sin(a).
[[gnu::always_inline]] inline F sinTurns(const D& t) {
  I cell;
  F f;
  floorLanes(t, cell, f);
  f -= 0.5f;  // sin(2 pi t) = -sin(2 pi f)
  const F s = max(min(f, 0.5f - f), -0.5f - f);
  return -sinHalfTurn(2.0f * kPi * s);
}

[[gnu::always_inline]] inline F unit(const U& h) {
  return toF((I)(h >> 8)) * (1.0f / 16777216.0f);  // h >> 8 < 2^24: exact, as noise::unit
}

// A pixel's lattice coordinates are taken relative to its reference point P0, the corner of
// the 4096 m world grid cell it lies in: the lattice image of P0 is split in double into a
// cell and a fraction (world coordinates reach ±41 km), the offset p - P0 (< 4096 m) is
// turned in float, to 0.25 mm, i.e. under 2e-4 cells of the finest lattice (3 m). Where all
// 16 pixels of a vector share P0, as along almost every image row, its lattice image is
// computed once (in scalar double: the same operations as the lane-wise path, so the same
// bits) and reused until P0 changes.
constexpr double kReferenceGrid = 4096.0;

struct Pixels {
  D x[kVectors], y[kVectors];          // world
  D ref_x[kVectors], ref_y[kVectors];  // P0
  F off_x[kVectors], off_y[kVectors];  // p - P0
  bool uniform[kVectors];              // all lanes share P0
  F fp[kVectors], inv_fp[kVectors];
  int vectors;
  float fp_min;  // over the real pixels, not the padding
};

struct Lattice {
  I ix[kVectors], iy[kVectors];
  F fx[kVectors], fy[kVectors];
};

[[gnu::always_inline]] inline void floorScalar(double q, int32_t& cell, float& fraction) {
  int32_t i = static_cast<int32_t>(q);
  i -= q < i;
  cell = i;
  fraction = static_cast<float>(q - i);
}

// floor in float, for the offsets' part of the lattice coordinates (|q| < 2^24).
[[gnu::always_inline]] inline void floorLanes(const F& q, I& cell, F& fraction) {
  I i = __builtin_convertvector(q, I);
  i += q < toF(i);  // -1 where truncated up
  cell = i;
  fraction = q - toF(i);
}

// Cell and fraction of the lattice coordinates M (x, y) + offset.
[[gnu::always_inline]] inline void toLattice(const Pixels& P, const double* M, double ox,
                                             double oy, Lattice& L) {
  const float m0 = static_cast<float>(M[0]), m1 = static_cast<float>(M[1]);
  const float m2 = static_cast<float>(M[2]), m3 = static_cast<float>(M[3]);
  double key_x = std::numeric_limits<double>::quiet_NaN(), key_y = key_x;
  I ref_cell_x{}, ref_cell_y{};
  F ref_frac_x{}, ref_frac_y{};
  for (int j = 0; j < P.vectors; ++j) {
    I cell_x, cell_y;
    F frac_x, frac_y;
    if (P.uniform[j]) {
      const double rx = P.ref_x[j][0], ry = P.ref_y[j][0];
      if (!(rx == key_x && ry == key_y)) {
        key_x = rx;
        key_y = ry;
        int32_t cx, cy;
        float fx, fy;
        floorScalar(M[0] * rx + M[1] * ry + ox, cx, fx);
        floorScalar(M[2] * rx + M[3] * ry + oy, cy, fy);
        ref_cell_x = I{} + cx;
        ref_cell_y = I{} + cy;
        ref_frac_x = splat(fx);
        ref_frac_y = splat(fy);
      }
      cell_x = ref_cell_x;
      cell_y = ref_cell_y;
      frac_x = ref_frac_x;
      frac_y = ref_frac_y;
    } else {
      floorLanes(M[0] * P.ref_x[j] + M[1] * P.ref_y[j] + ox, cell_x, frac_x);
      floorLanes(M[2] * P.ref_x[j] + M[3] * P.ref_y[j] + oy, cell_y, frac_y);
    }
    I ix, iy;
    floorLanes(frac_x + (m0 * P.off_x[j] + m1 * P.off_y[j]), ix, L.fx[j]);
    floorLanes(frac_y + (m2 * P.off_x[j] + m3 * P.off_y[j]), iy, L.fy[j]);
    L.ix[j] = cell_x + ix;
    L.iy[j] = cell_y + iy;
  }
}

struct Noise {
  F v[kVectors], dx[kVectors], dy[kVectors];
};

// All lanes of a vector in cell (ix[0], iy[0]).
[[gnu::always_inline]] inline bool oneCell(const I& ix, const I& iy) {
  return !any((ix ^ ix[0]) | (iy ^ iy[0]));
}

// noise::value() in float inside the cell: the corner values are exact (24-bit hashes), the
// quintic fade and the blend lose ~1e-7. Vectors within one cell, as for every coarse octave
// along a row, reuse the corner values of the last such vector when the cell is the same.
template <bool kGradient>
[[gnu::always_inline]] inline void valueNoise(const Pixels& P, const Lattice& L, uint32_t seed,
                                              Noise& s) {
  const uint32_t seed_term = seed * noise::kHashSeed;
  bool cached = false;
  int32_t cached_x = 0, cached_y = 0;
  F a{}, b{}, c{}, d{};
  for (int j = 0; j < P.vectors; ++j) {
    const I ix = L.ix[j], iy = L.iy[j];
    const bool one_cell = oneCell(ix, iy);
    if (!(one_cell && cached && ix[0] == cached_x && iy[0] == cached_y)) {
      // The four corners' hashes share their products (value_noise.h).
      const U hx0 = (U)ix * noise::kHashX, hx1 = hx0 + noise::kHashX;
      const U hy0 = ((U)iy * noise::kHashY) ^ seed_term;
      const U hy1 = ((U)iy * noise::kHashY + noise::kHashY) ^ seed_term;
      a = 2.0f * unit(noise::hashMix(hx0 ^ hy0)) - 1.0f;
      b = 2.0f * unit(noise::hashMix(hx1 ^ hy0)) - 1.0f;
      c = 2.0f * unit(noise::hashMix(hx0 ^ hy1)) - 1.0f;
      d = 2.0f * unit(noise::hashMix(hx1 ^ hy1)) - 1.0f;
      cached = one_cell;
      cached_x = ix[0];
      cached_y = iy[0];
    }
    const F u = L.fx[j], v = L.fy[j];
    const F su = u * u * u * (u * (u * 6.0f - 15.0f) + 10.0f);
    const F sv = v * v * v * (v * (v * 6.0f - 15.0f) + 10.0f);
    const F k1 = b - a, k2 = c - a, k3 = a - b - c + d;
    s.v[j] = a + k1 * su + k2 * sv + k3 * su * sv;
    if (!kGradient) continue;
    const F du = 30.0f * u * u * (u * (u - 2.0f) + 1.0f);
    const F dv = 30.0f * v * v * (v * (v - 2.0f) + 1.0f);
    s.dx[j] = du * (k1 + k3 * sv);
    s.dy[j] = dv * (k2 + k3 * su);
  }
}

// fBm (H ≈ 0.75) without the octaves finer than two footprints, thresholded with an edge one
// footprint wide (the footprint times the field's gradient); a smooth large-scale tone.
[[gnu::always_inline]] inline void patches(const Params& p, const Pixels& P, F* out) {
  F f[kVectors], gx[kVectors], gy[kVectors], tone[kVectors], w[kVectors];
  for (int j = 0; j < P.vectors; ++j) f[j] = gx[j] = gy[j] = tone[j] = F{};
  Lattice L;
  Noise s;
  for (const Octave& o : p.patches) {
    const float active_below = 0.5f * o.size;
    if (!(P.fp_min < active_below)) break;  // coarse to fine: no finer octave is active
    toLattice(P, o.to_lattice, 0.0, 0.0, L);
    valueNoise<true>(P, L, o.seed, s);
    const float g_scale = o.amp / o.size;
    for (int j = 0; j < P.vectors; ++j) {
      // The weight fades 1 -> 0 as t = size / 2fp goes 2 -> 1: (t-1)(5-t)/3 stands for
      // log2(t), with the same ends and rise, within 0.01 of it.
      const F t = clamp(o.size * 0.5f * P.inv_fp[j] - 1.0f, 0.0f, 1.0f);
      w[j] = where(P.fp[j] < active_below, t * (4.0f - t) * (1.0f / 3.0f));
      f[j] += w[j] * o.amp * s.v[j];
      const F gw = w[j] * g_scale;
      gx[j] += gw * (o.to_world[0] * s.dx[j] + o.to_world[1] * s.dy[j]);
      gy[j] += gw * (o.to_world[2] * s.dx[j] + o.to_world[3] * s.dy[j]);
    }
    if (!o.tone) continue;
    // The tone samples the octave's lattice with its axes swapped and shifted.
    const double swapped[4] = {o.to_lattice[2], o.to_lattice[3], o.to_lattice[0],
                               o.to_lattice[1]};
    toLattice(P, swapped, 17.1, -3.3, L);
    valueNoise<false>(P, L, o.seed ^ 0xa5a5a5a5u, s);
    for (int j = 0; j < P.vectors; ++j) tone[j] += w[j] * o.amp * s.v[j];
  }
  for (int j = 0; j < P.vectors; ++j) {
    const F edge = max(P.fp[j] * sqrtApprox(gx[j] * gx[j] + gy[j] * gy[j]), splat(1e-3f));
    const F dust = smoothstep(-edge, edge, f[j] - 0.1f);
    out[j] = (1.0f + p.dust_contrast * (dust - 0.5f)) * (1.0f + 0.12f * tone[j]);
  }
}

// Share of a disk of radius r covered at distance d, its edge softened over 1 / inv_w.
[[gnu::always_inline]] inline F coverage(const F& d, const F& r, const F& inv_w) {
  return clamp((r - d) * inv_w + 0.5f, 0.0f, 1.0f);
}

[[gnu::always_inline]] inline void rocks(const Params& p, const Pixels& P, F* m) {
  for (int j = 0; j < P.vectors; ++j) m[j] = splat(1.0f);
  Lattice L;
  for (const Octave& o : p.rocks) {
    const float c = o.size;
    // r <= 0.22 c, and a rock fades out below r = fp / 2.
    const float active_below = 0.44f * c;
    if (!(P.fp_min < active_below)) continue;
    toLattice(P, o.to_lattice, 0.0, 0.0, L);
    for (int j = 0; j < P.vectors; ++j) {
      const I ix = L.ix[j], iy = L.iy[j];
      // A vector without a rock leaves m as it is (alpha 0 in every lane).
      const I take = (unit(noise::hashLanes<U>(ix, iy, o.seed)) < o.density) &
                     (P.fp[j] < active_below);
      if (!any(take)) continue;
      const F u1 = unit(noise::hashLanes<U>(ix, iy, o.seed + 1));
      const F u2 = unit(noise::hashLanes<U>(ix, iy, o.seed + 2));
      const F u3 = unit(noise::hashLanes<U>(ix, iy, o.seed + 3));
      const F u4 = unit(noise::hashLanes<U>(ix, iy, o.seed + 4));
      // Centre jitter ±0.06 c, radius <= 0.22 c, shadow offset <= 0.7 r: rock and shadow
      // stay inside the cell, so one cell per octave is enough. Offsets from the centre are
      // taken within the cell, where float resolves micrometres.
      const F dx = (L.fx[j] - (0.44f + 0.12f * u1)) * c;
      const F dy = (L.fy[j] - (0.44f + 0.12f * u2)) * c;
      const F r = c * (0.1f + 0.12f * u3);
      const F fade = clamp((r * P.inv_fp[j] - 0.5f) * (1.0f / 1.5f), 0.0f, 1.0f);
      const F alpha = where(take, fade);
      const F inv_w = 1.0f / max(P.fp[j], 0.04f * r);
      const F cov_rock = coverage(sqrtApprox(dx * dx + dy * dy), r, inv_w);
      const F sx = dx + p.shadow_offset * r * p.sun_x;
      const F sy = dy + p.shadow_offset * r * p.sun_y;
      const F cov_shadow = coverage(sqrtApprox(sx * sx + sy * sy), r, inv_w) * (1.0f - cov_rock);
      const F lit = clamp((dx * p.sun_x + dy * p.sun_y) / r, -1.0f, 1.0f);
      const F tone = (0.85f + 0.4f * u4) * (1.0f + p.rock_contrast * lit);
      const F here = 1.0f + cov_rock * (tone - 1.0f) + cov_shadow * (p.rock_shadow - 1.0f);
      m[j] *= 1.0f + alpha * (here - 1.0f);
    }
  }
}

[[gnu::always_inline]] inline void craters(const Params& p, const Pixels& P, F* m) {
  for (int j = 0; j < P.vectors; ++j) m[j] = splat(1.0f);
  const float cc = p.crater_contrast;
  Lattice L;
  for (const Octave& o : p.craters) {
    const float c = o.size;
    // R <= 0.22 c, and a craterlet fades out below R = 0.75 fp.
    const float active_below = 0.22f * c / 0.75f;
    if (!(P.fp_min < active_below)) continue;
    toLattice(P, o.to_lattice, 0.0, 0.0, L);
    for (int j = 0; j < P.vectors; ++j) {
      const I ix = L.ix[j], iy = L.iy[j];
      // A vector without a craterlet leaves m as it is (alpha 0 in every lane).
      const I take = (unit(noise::hashLanes<U>(ix, iy, o.seed)) < p.crater_density) &
                     (P.fp[j] < active_below);
      if (!any(take)) continue;
      const F u1 = unit(noise::hashLanes<U>(ix, iy, o.seed + 1));
      const F u2 = unit(noise::hashLanes<U>(ix, iy, o.seed + 2));
      const F u3 = unit(noise::hashLanes<U>(ix, iy, o.seed + 3));
      // Rim out to 1.25 R <= 0.275 c around a centre jittered by ±0.06 c: inside the cell.
      const F lx = (L.fx[j] - (0.44f + 0.12f * u1)) * c;
      const F ly = (L.fy[j] - (0.44f + 0.12f * u2)) * c;
      const F dx = o.to_world[0] * lx + o.to_world[1] * ly;  // back in world axes
      const F dy = o.to_world[2] * lx + o.to_world[3] * ly;
      const F R = c * (0.1f + 0.12f * u3);
      const F inv_R = 1.0f / R;
      const F fade = clamp((R * P.inv_fp[j] - 0.75f) * (1.0f / 1.5f), 0.0f, 1.0f);
      const F alpha = where(take, fade);
      const F r = sqrtApprox(dx * dx + dy * dy) * inv_R;
      const F inv_wr = 1.0f / max(P.fp[j] * inv_R, splat(0.03f));
      const F inside = coverage(r, splat(1.0f), inv_wr);
      const F ring = coverage(r, splat(1.25f), inv_wr) - inside;
      const F toward_sun = (dx * p.sun_x + dy * p.sun_y) * inv_R;
      // The wall away from the sun faces it (bright), the near wall is in shade; the outer
      // rim flank on the sun side is lit.
      const F bowl =
          max(splat(0.15f), 1.0f - 1.2f * cc * toward_sun * min(splat(1.0f), r * 1.5f));
      const F rim = 1.0f + 0.8f * cc * clamp(toward_sun, -1.25f, 1.25f);
      const F here = 1.0f + inside * (bowl - 1.0f) + ring * (rim - 1.0f);
      m[j] *= 1.0f + alpha * (here - 1.0f);
    }
  }
}

[[gnu::always_inline]] inline void ripples(const Params& p, const Pixels& P, F* m) {
  for (int j = 0; j < P.vectors; ++j) m[j] = splat(1.0f);
  const float lambda = p.ripple_wavelength;
  // Ripples fade out from 4 to 2 footprints per wavelength.
  const float active_below = 0.5f * lambda;
  if (!(p.ripple_contrast > 0.0f) || !(P.fp_min < active_below)) return;
  Lattice L;
  Noise mask, bend, wander;
  const double patch_scale[4] = {1.0 / 150.0, 0.0, 0.0, 1.0 / 150.0};
  const double bend_scale[4] = {1.0 / 800.0, 0.0, 0.0, 1.0 / 800.0};
  const double wander_scale[4] = {1.0 / 60.0, 0.0, 0.0, 1.0 / 60.0};
  toLattice(P, patch_scale, 0.0, 0.0, L);
  valueNoise<false>(P, L, p.ripple_seeds[2], mask);
  toLattice(P, bend_scale, 0.0, 0.0, L);
  valueNoise<false>(P, L, p.ripple_seeds[0], bend);
  toLattice(P, wander_scale, 0.0, 0.0, L);
  valueNoise<false>(P, L, p.ripple_seeds[1], wander);
  const double inv_lambda = 1.0 / p.ripple_wavelength;
  for (int j = 0; j < P.vectors; ++j) {
    const F fade = clamp((lambda * P.inv_fp[j] - 2.0f) * 0.5f, 0.0f, 1.0f);
    const F alpha = where(P.fp[j] < active_below, fade);
    // Ripples live in patches (mask > 0); crests run straight over tens of wavelengths and
    // bend slowly: theta in [0.3, 0.9] rad keeps sin's and cos's arguments in the
    // polynomial's range.
    const F in_patch = smoothstep(splat(0.0f), splat(0.4f), mask.v[j]);
    const F theta = 0.6f + 0.3f * bend.v[j];
    const D cos_t = toD(sinHalfTurn(0.5f * kPi - theta)), sin_t = toD(sinHalfTurn(theta));
    // The phase in double: x / lambda reaches ~2e4 turns.
    const D phase = (P.x[j] * cos_t + P.y[j] * sin_t) * inv_lambda + toD(0.4f * wander.v[j]);
    m[j] = 1.0f + p.ripple_contrast * alpha * in_patch * sinTurns(phase);
  }
}

// out[i] for i < n <= kChunk.
[[gnu::always_inline]] inline void run(const Params& p, const double* x, const double* y,
                                       const double* footprint, double* out, int n) {
  // Lanes past n repeat pixel 0: finite inputs whose results are dropped.
  Pixels P;
  P.vectors = (n + kLanes - 1) / kLanes;
  alignas(64) double xs[kChunk], ys[kChunk], rxs[kChunk], rys[kChunk];
  alignas(32) float fs[kChunk], oxs[kChunk], oys[kChunk];
  float fp_min = std::numeric_limits<float>::infinity();
  for (int i = 0; i < P.vectors * kLanes; ++i) {
    const int k = i < n ? i : 0;
    xs[i] = x[k];
    ys[i] = y[k];
    rxs[i] = std::floor(x[k] * (1.0 / kReferenceGrid)) * kReferenceGrid;
    rys[i] = std::floor(y[k] * (1.0 / kReferenceGrid)) * kReferenceGrid;
    oxs[i] = static_cast<float>(x[k] - rxs[i]);
    oys[i] = static_cast<float>(y[k] - rys[i]);
    fs[i] = static_cast<float>(std::max(footprint[k], 1e-3));
    if (i < n) fp_min = std::min(fp_min, fs[i]);
  }
  P.fp_min = fp_min;
  for (int j = 0; j < P.vectors; ++j) {
    const int o = kLanes * j;
    std::memcpy(&P.x[j], xs + o, sizeof(D));
    std::memcpy(&P.y[j], ys + o, sizeof(D));
    std::memcpy(&P.ref_x[j], rxs + o, sizeof(D));
    std::memcpy(&P.ref_y[j], rys + o, sizeof(D));
    std::memcpy(&P.off_x[j], oxs + o, sizeof(F));
    std::memcpy(&P.off_y[j], oys + o, sizeof(F));
    std::memcpy(&P.fp[j], fs + o, sizeof(F));
    P.inv_fp[j] = 1.0f / P.fp[j];
    P.uniform[j] = std::all_of(rxs + o, rxs + o + kLanes, [&](double r) { return r == rxs[o]; }) &&
                   std::all_of(rys + o, rys + o + kLanes, [&](double r) { return r == rys[o]; });
  }
  F a[kVectors], layer[kVectors];
  patches(p, P, a);
  rocks(p, P, layer);
  for (int j = 0; j < P.vectors; ++j) a[j] *= layer[j];
  craters(p, P, layer);
  for (int j = 0; j < P.vectors; ++j) a[j] *= layer[j];
  ripples(p, P, layer);
  alignas(32) float result[kChunk];
  for (int j = 0; j < P.vectors; ++j) {
    const F v = clamp(p.base * a[j] * layer[j], 0.01f, 1.0f);
    std::memcpy(result + kLanes * j, &v, sizeof(F));
  }
  for (int i = 0; i < n; ++i) out[i] = result[i];
}

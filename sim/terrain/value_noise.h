#pragma once

#include <cmath>
#include <cstdint>

// Lattice value noise with analytic derivatives and integer hashing: the procedural building
// block of the canyon relief and the albedo. Pure functions of (x, y, seed), so results are
// identical across runs, threads and call order.
namespace sirvio::sim::noise {

// A 32-bit avalanche mix (lowbias32 finalizer) of x kHashX ^ y kHashY ^ seed kHashSeed,
// products mod 2^32, so neighbouring cells share their products
// ((x + 1) kHashX = x kHashX + kHashX). U is uint32_t or a GCC vector of them (hashLanes).
constexpr uint32_t kHashX = 0x8da6b343u, kHashY = 0xd8163841u, kHashSeed = 0xcb1ab31fu;
template <class U>
inline U hashMix(const U& input) {
  U h = input;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}

inline uint32_t hash(int32_t x, int32_t y, uint32_t seed) {
  return hashMix(static_cast<uint32_t>(x) * kHashX ^ static_cast<uint32_t>(y) * kHashY ^
                 seed * kHashSeed);
}

// hash() lane by lane on GCC vector types (U: unsigned, I: signed 32-bit lanes of one width).
template <class U, class I>
inline U hashLanes(const I& x, const I& y, uint32_t seed) {
  return hashMix((U)x * kHashX ^ (U)y * kHashY ^ seed * kHashSeed);
}

// Uniform in [0, 1).
inline double unit(uint32_t h) { return (h >> 8) * (1.0 / 16777216.0); }
inline double unit(int32_t x, int32_t y, uint32_t seed) { return unit(hash(x, y, seed)); }
// Uniform in [-1, 1).
inline double signedUnit(int32_t x, int32_t y, uint32_t seed) {
  return 2.0 * unit(x, y, seed) - 1.0;
}

// Seed of octave k derived from a base seed.
inline uint32_t octaveSeed(uint64_t seed, int k) {
  return hash(static_cast<int32_t>(seed), static_cast<int32_t>(seed >> 32), 0x9e3779b9u + k);
}

struct Sample {
  double v = 0.0, dx = 0.0, dy = 0.0;  // value in [-1, 1] and its gradient
};

// Maximum |gradient| of value() on a unit lattice: quintic fade slope 15/8, corner values
// differing by at most 2, in both axes.
constexpr double kValueNoiseGradientBound = 2.0 * 1.875 * 1.41421356237309505;

// Value noise on a unit lattice with C2 quintic interpolation.
inline Sample value(double x, double y, uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int32_t ix = static_cast<int32_t>(fx), iy = static_cast<int32_t>(fy);
  const double u = x - fx, v = y - fy;
  const double su = u * u * u * (u * (u * 6.0 - 15.0) + 10.0);
  const double sv = v * v * v * (v * (v * 6.0 - 15.0) + 10.0);
  const double du = 30.0 * u * u * (u * (u - 2.0) + 1.0);
  const double dv = 30.0 * v * v * (v * (v - 2.0) + 1.0);
  const double a = signedUnit(ix, iy, seed), b = signedUnit(ix + 1, iy, seed);
  const double c = signedUnit(ix, iy + 1, seed), d = signedUnit(ix + 1, iy + 1, seed);
  const double k1 = b - a, k2 = c - a, k3 = a - b - c + d;
  Sample s;
  s.v = a + k1 * su + k2 * sv + k3 * su * sv;
  s.dx = du * (k1 + k3 * sv);
  s.dy = dv * (k2 + k3 * su);
  return s;
}

inline double smoothstep(double e0, double e1, double x) {
  const double t = std::fmin(1.0, std::fmax(0.0, (x - e0) / (e1 - e0)));
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace sirvio::sim::noise

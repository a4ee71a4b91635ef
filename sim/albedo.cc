#include "sim/albedo.h"

#include <algorithm>
#include <cmath>

#include "sim/terrain_noise.h"

namespace sirvio::sim {
namespace {

// Share of a disk of radius r covered at distance d, its edge softened over width w.
inline double coverage(double d, double r, double w) {
  return std::clamp((r - d) / w + 0.5, 0.0, 1.0);
}

}  // namespace

Albedo::Albedo(const AlbedoOptions& options, const Eigen::Vector3d& sun_W) : options_(options) {
  const Eigen::Vector2d h = sun_W.head<2>();
  sun_h_ = h.norm() > 1e-9 ? Eigen::Vector2d(h.normalized()) : Eigen::Vector2d::UnitX();
  const double cot_elevation = h.norm() / std::max(sun_W.z(), 1e-3);
  // Kept below 0.7 radii so a shadow stays inside its rock's cell (see rocks()).
  shadow_offset_ = std::min(0.7, 0.2 + 0.4 * cot_elevation);
  const uint64_t seed = options.seed;
  int k = 0;
  // Octaves below 8 m would add less than 1% (0.6^9) to the field; its edges stay one
  // footprint sharp at any scale through the threshold below.
  for (double size = 4096.0; size >= 8.0; size *= 0.5, ++k) {
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(0.7 * k + 0.3).toRotationMatrix();
    patch_octaves_.push_back(
        {size, noise::octaveSeed(seed, 200 + k), R, R / size, 1.0 / size, 0.0});
  }
  k = 0;
  for (double size = options.min_feature_m / 0.1; size <= 64.0; size *= 2.0, ++k)
    // Bigger rocks are rarer.
    rock_octaves_.push_back({size, noise::octaveSeed(seed, 300 + k), Eigen::Matrix2d::Identity(),
                             Eigen::Matrix2d::Identity() / size, 1.0 / size,
                             options.rock_density * std::pow(0.8, k)});
  k = 0;
  for (double size = 4.0; size <= 4096.0; size *= 2.0, ++k) {
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(1.1 * k).toRotationMatrix();
    crater_octaves_.push_back(
        {size, noise::octaveSeed(seed, 400 + k), R, R / size, 1.0 / size, 0.0});
  }
  const uint32_t s = noise::octaveSeed(seed, 500);
  ripple_seeds_ = {s, s + 1, s + 2};
}

double Albedo::value(double x, double y, double footprint) const {
  const double fp = std::max(footprint, 1e-3);
  const double a = options_.base * patches(x, y, fp) * rocks(x, y, fp) * craters(x, y, fp) *
                   ripples(x, y, fp);
  return std::clamp(a, 0.01, 1.0);
}

double Albedo::patches(double x, double y, double fp) const {
  // fBm (H ≈ 0.75) without the octaves finer than two footprints, thresholded with an edge
  // one footprint wide (the footprint times the field's gradient); a smooth large-scale tone.
  double n = 0.0, tone = 0.0;
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  double amp = 1.0;
  const Eigen::Vector2d p(x, y);
  for (const Octave& o : patch_octaves_) {
    // Octaves are coarse to fine: the fade weight log2(size / 2fp) needs a logarithm only
    // inside the one-octave fade band.
    if (o.size <= 2.0 * fp) break;
    const double w = o.size >= 4.0 * fp ? 1.0 : std::log2(o.size / (2.0 * fp));
    const Eigen::Vector2d q = o.R_scaled * p;
    const noise::Sample s = noise::value(q.x(), q.y(), o.seed);
    n += w * amp * s.v;
    g += (w * amp / o.size) * (o.R.transpose() * Eigen::Vector2d(s.dx, s.dy));
    if (o.size >= 256.0)
      tone += w * amp * noise::value(q.y() + 17.1, q.x() - 3.3, o.seed ^ 0xa5a5a5a5u).v;
    amp *= 0.6;
  }
  const double edge = std::max(fp * g.norm(), 1e-3);
  const double dust = noise::smoothstep(-edge, edge, n - 0.1);
  return (1.0 + options_.dust_contrast * (dust - 0.5)) * (1.0 + 0.12 * tone);
}

double Albedo::rocks(double x, double y, double fp) const {
  double m = 1.0;
  const double shadow = std::max(0.1, 1.0 - 1.4 * options_.rock_contrast);
  for (const Octave& o : rock_octaves_) {
    const double c = o.size;
    const double r_max = 0.22 * c;
    if (r_max < 0.5 * fp) continue;
    const int32_t ix = static_cast<int32_t>(std::floor(x * o.inv_size));
    const int32_t iy = static_cast<int32_t>(std::floor(y * o.inv_size));
    const uint32_t h = noise::hash(ix, iy, o.seed);
    if (noise::unit(h) >= o.density) continue;
    const double u1 = noise::unit(noise::hash(ix, iy, o.seed + 1));
    const double u2 = noise::unit(noise::hash(ix, iy, o.seed + 2));
    const double u3 = noise::unit(noise::hash(ix, iy, o.seed + 3));
    const double u4 = noise::unit(noise::hash(ix, iy, o.seed + 4));
    // Centre jitter ±0.06 c, radius <= 0.22 c, shadow offset <= 0.7 r: rock and shadow stay
    // inside the cell, so one cell per octave is enough.
    const Eigen::Vector2d centre((ix + 0.44 + 0.12 * u1) * c, (iy + 0.44 + 0.12 * u2) * c);
    const double r = c * (0.1 + 0.12 * u3);
    const double alpha = std::clamp((r / fp - 0.5) / 1.5, 0.0, 1.0);
    if (alpha <= 0.0) continue;
    const double w = std::max(fp, 0.04 * r);
    const Eigen::Vector2d d = Eigen::Vector2d(x, y) - centre;
    const double cov_rock = coverage(d.norm(), r, w);
    const double cov_shadow =
        coverage((d + shadow_offset_ * r * sun_h_).norm(), r, w) * (1.0 - cov_rock);
    const double lit = std::clamp(d.dot(sun_h_) / r, -1.0, 1.0);
    const double tone = (0.85 + 0.4 * u4) * (1.0 + options_.rock_contrast * lit);
    const double here = 1.0 + cov_rock * (tone - 1.0) + cov_shadow * (shadow - 1.0);
    m *= 1.0 + alpha * (here - 1.0);
  }
  return m;
}

double Albedo::craters(double x, double y, double fp) const {
  double m = 1.0;
  const double cc = options_.crater_contrast;
  const Eigen::Vector2d p(x, y);
  for (const Octave& o : crater_octaves_) {
    const double c = o.size;
    if (0.22 * c < 0.75 * fp) continue;
    const Eigen::Vector2d q = o.R * p;
    const int32_t ix = static_cast<int32_t>(std::floor(q.x() * o.inv_size));
    const int32_t iy = static_cast<int32_t>(std::floor(q.y() * o.inv_size));
    if (noise::unit(noise::hash(ix, iy, o.seed)) >= options_.crater_density) continue;
    const double u1 = noise::unit(noise::hash(ix, iy, o.seed + 1));
    const double u2 = noise::unit(noise::hash(ix, iy, o.seed + 2));
    const double u3 = noise::unit(noise::hash(ix, iy, o.seed + 3));
    // Rim out to 1.25 R <= 0.275 c around a centre jittered by ±0.06 c: inside the cell.
    const Eigen::Vector2d centre((ix + 0.44 + 0.12 * u1) * c, (iy + 0.44 + 0.12 * u2) * c);
    const double R = c * (0.1 + 0.12 * u3);
    const double alpha = std::clamp((R / fp - 0.75) / 1.5, 0.0, 1.0);
    if (alpha <= 0.0) continue;
    const Eigen::Vector2d d = o.R.transpose() * (q - centre);  // back in world axes
    const double r = d.norm() / R;
    const double wr = std::max(fp / R, 0.03);
    const double inside = coverage(r, 1.0, wr);
    const double ring = coverage(r, 1.25, wr) - inside;
    const double toward_sun = d.dot(sun_h_) / R;
    // The wall away from the sun faces it (bright), the near wall is in shade; the outer rim
    // flank on the sun side is lit.
    const double bowl = std::max(0.15, 1.0 - 1.2 * cc * toward_sun * std::min(1.0, r * 1.5));
    const double rim = 1.0 + 0.8 * cc * std::clamp(toward_sun, -1.25, 1.25);
    const double here = 1.0 + inside * (bowl - 1.0) + ring * (rim - 1.0);
    m *= 1.0 + alpha * (here - 1.0);
  }
  return m;
}

double Albedo::ripples(double x, double y, double fp) const {
  const double lambda = options_.ripple_wavelength_m;
  const double alpha = std::clamp((lambda / fp - 2.0) / 2.0, 0.0, 1.0);
  if (alpha <= 0.0 || options_.ripple_contrast <= 0.0) return 1.0;
  // Outside the ripple patches (mask 0) nothing else needs evaluating.
  const double mask =
      noise::smoothstep(0.0, 0.4, noise::value(x / 150.0, y / 150.0, ripple_seeds_[2]).v);
  if (mask <= 0.0) return 1.0;
  // Crests run straight over tens of wavelengths and bend slowly.
  const double theta = 0.6 + 0.3 * noise::value(x / 800.0, y / 800.0, ripple_seeds_[0]).v;
  const double phase = (x * std::cos(theta) + y * std::sin(theta)) / lambda +
                       0.4 * noise::value(x / 60.0, y / 60.0, ripple_seeds_[1]).v;
  return 1.0 + options_.ripple_contrast * alpha * mask * std::sin(2.0 * M_PI * phase);
}

}  // namespace sirvio::sim

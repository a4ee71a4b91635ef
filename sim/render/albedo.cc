#include "sim/render/albedo.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "sim/terrain/value_noise.h"

namespace sirvio::sim {
namespace {

// A kernel octave of cell `size` whose lattice is turned by R.
albedo_kernel::Octave octave(double size, uint32_t seed, const Eigen::Matrix2d& R) {
  albedo_kernel::Octave o{};
  const Eigen::Matrix2d to_lattice = R / size;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) {
      o.to_lattice[2 * r + c] = to_lattice(r, c);
      o.to_world[2 * r + c] = static_cast<float>(R(c, r));
    }
  o.size = static_cast<float>(size);
  o.seed = seed;
  return o;
}

}  // namespace

Albedo::Albedo(const AlbedoOptions& options, const Eigen::Vector3d& sun_W) {
  albedo_kernel::Params& p = params_;
  const Eigen::Vector2d h = sun_W.head<2>();
  const Eigen::Vector2d sun_h =
      h.norm() > 1e-9 ? Eigen::Vector2d(h.normalized()) : Eigen::Vector2d::UnitX();
  p.sun_x = static_cast<float>(sun_h.x());
  p.sun_y = static_cast<float>(sun_h.y());
  const double cot_elevation = h.norm() / std::max(sun_W.z(), 1e-3);
  // Kept below 0.7 radii so a shadow stays inside its rock's cell (see the kernel's rocks).
  p.shadow_offset = static_cast<float>(std::min(0.7, 0.2 + 0.4 * cot_elevation));
  p.base = static_cast<float>(options.base);
  p.dust_contrast = static_cast<float>(options.dust_contrast);
  p.rock_contrast = static_cast<float>(options.rock_contrast);
  p.rock_shadow = static_cast<float>(std::max(0.1, 1.0 - 1.4 * options.rock_contrast));
  p.crater_contrast = static_cast<float>(options.crater_contrast);
  p.crater_density = static_cast<float>(options.crater_density);
  p.ripple_contrast = static_cast<float>(options.ripple_contrast);
  p.ripple_wavelength = static_cast<float>(options.ripple_wavelength_m);

  const uint64_t seed = options.seed;
  int k = 0;
  // Octaves below 8 m would add less than 1% (0.6^9) to the field; its edges stay one
  // footprint sharp at any scale through the threshold.
  double amp = 1.0;
  for (double size = 4096.0; size >= 8.0; size *= 0.5, ++k, amp *= 0.6) {
    albedo_kernel::Octave o = octave(size, noise::octaveSeed(seed, 200 + k),
                                     Eigen::Rotation2Dd(0.7 * k + 0.3).toRotationMatrix());
    o.amp = static_cast<float>(amp);
    o.tone = size >= 256.0;
    p.patches.push_back(o);
  }
  k = 0;
  for (double size = options.min_feature_m / 0.1; size <= 64.0; size *= 2.0, ++k) {
    albedo_kernel::Octave o =
        octave(size, noise::octaveSeed(seed, 300 + k), Eigen::Matrix2d::Identity());
    o.density = static_cast<float>(options.rock_density * std::pow(0.8, k));  // bigger: rarer
    p.rocks.push_back(o);
  }
  k = 0;
  for (double size = 4.0; size <= 4096.0; size *= 2.0, ++k)
    p.craters.push_back(octave(size, noise::octaveSeed(seed, 400 + k),
                               Eigen::Rotation2Dd(1.1 * k).toRotationMatrix()));
  const uint32_t s = noise::octaveSeed(seed, 500);
  p.ripple_seeds[0] = s;
  p.ripple_seeds[1] = s + 1;
  p.ripple_seeds[2] = s + 2;
}

double Albedo::value(double x, double y, double footprint) const {
  double a;
  albedo_kernel::evaluate(params_, &x, &y, &footprint, &a, 1);
  return a;
}

void Albedo::values(const double* x, const double* y, const double* footprint, double* out,
                    int n) const {
  for (int i = 0; i < n; i += albedo_kernel::kChunk) {
    const int m = std::min(albedo_kernel::kChunk, n - i);
    albedo_kernel::evaluate(params_, x + i, y + i, footprint + i, out + i, m);
  }
}

}  // namespace sirvio::sim

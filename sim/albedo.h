#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "sim/render_options.h"

namespace sirvio::sim {

// Procedural surface albedo in world coordinates (x, y), band-limited to a footprint: every
// layer leaves out (or fades to its mean) what is smaller than the footprint and softens its
// edges to the footprint's width, so a pixel sees the average of what it covers and the
// image neither aliases nor flickers as the footprint shrinks from ~40 m (12 km) to ~0.6 m
// (200 m). Layers, multiplied:
//  - dust and bedrock patches: a thresholded fBm, whose fractal outline gives sharp edges at
//    every scale;
//  - rocks (1–64 m cells): bright sunlit disks with their shadows cast away from the sun;
//  - craterlets (4 m – 4 km cells): bowls lit on the far wall, bright rims on the sun side;
//  - aeolian ripples in patches.
// Rocks and craterlets give FAST corners at every altitude; plain value noise does not.
class Albedo {
 public:
  Albedo(const AlbedoOptions& options, const Eigen::Vector3d& sun_W);

  // Albedo in (0, 1] at (x, y) for a footprint of `footprint` metres.
  double value(double x, double y, double footprint) const;

 private:
  double patches(double x, double y, double footprint) const;
  double rocks(double x, double y, double footprint) const;
  double craters(double x, double y, double footprint) const;
  double ripples(double x, double y, double footprint) const;

  AlbedoOptions options_;
  Eigen::Vector2d sun_h_;     // unit horizontal direction towards the sun
  double shadow_offset_;      // rock shadow offset, in rock radii
  struct Octave {
    double size;
    uint32_t seed;
    Eigen::Matrix2d R;
    Eigen::Matrix2d R_scaled;  // R / size: world to lattice coordinates
    double inv_size;           // 1 / size: cell index without a division
    double density;            // rocks: probability that a cell holds one
  };
  std::vector<Octave> patch_octaves_, rock_octaves_, crater_octaves_;
  std::array<uint32_t, 3> ripple_seeds_;  // crest direction, phase wander, patch mask
};

}  // namespace sirvio::sim

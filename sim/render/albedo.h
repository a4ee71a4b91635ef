#pragma once

#include <Eigen/Core>

#include "sim/render/albedo_kernel.h"
#include "sim/render/render_options.h"

namespace sirvio::sim {

// Procedural surface albedo in world coordinates (x, y), band-limited to a footprint: every
// layer leaves out (or fades to its mean) what is smaller than the footprint and softens its
// edges to the footprint's width, so a pixel sees the average of what it covers and the
// image neither aliases nor flickers as the footprint shrinks from ~40 m (12 km) to ~0.6 m
// (200 m). Layers, multiplied:
//  - dust and bedrock patches: a thresholded fBm, whose fractal outline gives sharp edges at
//    every scale;
//  - rocks (cells from min_feature_m / 0.1 = 3 m to 64 m): bright sunlit disks with their
//    shadows cast away from the sun;
//  - craterlets (4 m – 4 km cells): bowls lit on the far wall, bright rims on the sun side;
//  - aeolian ripples in patches.
// Rocks and craterlets give FAST corners at every altitude; plain value noise does not.
// Evaluated in batches (sim/render/albedo_kernel.h): one octave at a time over many pixels, in SIMD.
class Albedo {
 public:
  Albedo(const AlbedoOptions& options, const Eigen::Vector3d& sun_W);

  // Albedo in (0, 1] at (x, y) for a footprint of `footprint` metres; equals values() for
  // that pixel bit for bit.
  double value(double x, double y, double footprint) const;

  // out[i] = value(x[i], y[i], footprint[i]) for i < n, e.g. one image row: much faster per
  // pixel than value(). A pixel's result does not depend on the other pixels or on n.
  void values(const double* x, const double* y, const double* footprint, double* out,
              int n) const;

 private:
  albedo_kernel::Params params_;
};

}  // namespace sirvio::sim

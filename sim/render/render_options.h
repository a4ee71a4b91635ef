#pragma once

#include "core/config.h"

// Renderer settings: the "render" subsection of the "sim" section.
namespace sirvio::sim {

// The procedural albedo: multiplicative layers, each band-limited to the pixel footprint.
struct AlbedoOptions {
  uint64_t seed = 11;
  double base = 0.55;             // mean albedo
  double dust_contrast = 0.35;    // large dust / bedrock patches with sharp edges
  double rock_density = 0.35;     // probability that a cell of a rock octave holds a rock
  double rock_contrast = 0.45;
  double crater_density = 0.15;   // probability that a cell of a craterlet octave holds one
  double crater_contrast = 0.5;
  double ripple_contrast = 0.1;   // aeolian ripples
  double ripple_wavelength_m = 3.0;
  double min_feature_m = 0.3;     // smallest rock / craterlet size

  template <class V>
  void visit(V& v) {
    v.field("seed", seed, "albedo generator seed");
    v.field("base", base, "mean albedo", Check{0.0, 1.0, true, false, {}});
    v.field("dust_contrast", dust_contrast, "0..1", Check::between(0, 1));
    v.field("rock_density", rock_density, "0..1", Check::between(0, 1));
    v.field("rock_contrast", rock_contrast, "0..1", Check::between(0, 1));
    v.field("crater_density", crater_density, "0..1", Check::between(0, 1));
    v.field("crater_contrast", crater_contrast, "0..1", Check::between(0, 1));
    v.field("ripple_contrast", ripple_contrast, "0..1", Check::between(0, 1));
    v.field("ripple_wavelength_m", ripple_wavelength_m, "m", Check::positive());
    v.field("min_feature_m", min_feature_m, "smallest rock or craterlet, m", Check::positive());
  }
};

struct RenderOptions {
  double sun_azimuth_deg = 30.0;    // from +x towards +y
  double sun_elevation_deg = 35.0;  // above the horizon
  double ambient = 0.15;            // fraction of light that is not direct sun
  double exposure = 0.8;            // grey level = 255 · exposure · radiance (clamped)
  int threads = 1;                  // render threads
  double mesh_cell_px = 2.0;        // terrain mesh cell size in the image, pixels
  AlbedoOptions albedo;

  template <class V>
  void visit(V& v) {
    v.field("sun_azimuth_deg", sun_azimuth_deg, "sun direction from +x towards +y");
    v.field("sun_elevation_deg", sun_elevation_deg, "sun above the horizon",
            Check{0.0, 90.0, true, false, {}});
    v.field("ambient", ambient, "share of non-directional light", Check::between(0, 1));
    v.field("exposure", exposure, "grey = 255 * exposure * radiance", Check::positive());
    v.field("threads", threads, "render threads", Check::between(1, 256));
    v.field("mesh_cell_px", mesh_cell_px, "terrain mesh cell in the image, px",
            Check::between(0.5, 8));
    v.section("albedo", albedo);
  }
};

}  // namespace sirvio::sim

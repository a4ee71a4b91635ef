#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "core/config.h"

// Which terrain to build and its parameters: the "terrain" subsection of the "sim" section.
namespace sirvio::sim {

struct TerrainOptions {
  std::string type = "canyon";  // canyon | flat | tilted | dtm
  uint64_t seed = 1;

  // canyon: a procedural Valles-Marineris-like chasma system on a square grid centred on
  // the origin, with analytic detail octaves below the grid spacing.
  double size_m = 81920.0;          // side of the square
  double grid_spacing_m = 40.0;     // heightfield post spacing
  double plateau_height_m = 4500.0; // plateau level above the datum
  double floor_height_m = -4000.0;  // canyon floor level
  double canyon_floor_half_width_m = 4000.0;
  double canyon_wall_width_m = 7000.0;  // horizontal extent of a wall (sets its slope)
  int canyon_branches = 3;              // side chasmata off the main trough
  double roughness_m = 250.0;           // fBm amplitude at the largest wavelength
  double crater_density = 1.0;          // craters per 100 km² with radius >= 1 km
  double detail_amplitude_m = 3.2;      // amplitude of the first sub-grid octave (wavelength
                                        // 2 grid spacings); 0 turns detail off
  double detail_min_wavelength_m = 0.25;

  // flat: z = flat_height_m everywhere inside a square of size_m.
  double flat_height_m = 0.0;

  // tilted: the plane through tilt_point with unit normal from slope and azimuth.
  Eigen::Vector3d tilt_point = Eigen::Vector3d::Zero();
  double tilt_slope_deg = 20.0;
  double tilt_azimuth_deg = 0.0;  // direction of steepest ascent, from +x towards +y

  // dtm: a GDAL raster (GeoTIFF, PDS3 .IMG as HiRISE DTMs), heights in metres.
  std::string dtm_path;
  int dtm_band = 1;
  double dtm_nodata_fill_m = 0.0;  // nodata holes are filled from valid neighbours; this
                                   // is used where none exists
  bool dtm_center = true;          // put the raster's centre at the world origin

  template <class V>
  void visit(V& v) {
    v.field("type", type, "canyon | flat | tilted | dtm",
            Check::oneOf({"canyon", "flat", "tilted", "dtm"}));
    v.field("seed", seed, "terrain generator seed");
    v.field("size_m", size_m, "side of the square terrain, m", Check::positive());
    v.field("grid_spacing_m", grid_spacing_m, "canyon heightfield post spacing, m",
            Check::positive());
    v.field("plateau_height_m", plateau_height_m, "canyon plateau level, m");
    v.field("floor_height_m", floor_height_m, "canyon floor level, m");
    v.field("canyon_floor_half_width_m", canyon_floor_half_width_m, "m", Check::positive());
    v.field("canyon_wall_width_m", canyon_wall_width_m, "horizontal extent of a wall, m",
            Check::positive());
    v.field("canyon_branches", canyon_branches, "side chasmata", Check::between(0, 16));
    v.field("roughness_m", roughness_m, "fBm amplitude, m", Check::nonNegative());
    v.field("crater_density", crater_density, "craters >= 1 km radius per 100 km^2",
            Check::nonNegative());
    v.field("detail_amplitude_m", detail_amplitude_m, "first sub-grid octave amplitude, m",
            Check::nonNegative());
    v.field("detail_min_wavelength_m", detail_min_wavelength_m, "finest detail octave, m",
            Check::positive());
    v.field("flat_height_m", flat_height_m, "flat terrain height, m");
    v.field("tilt_point", tilt_point, "a point of the tilted plane, m");
    v.field("tilt_slope_deg", tilt_slope_deg, "tilted plane slope", Check{0.0, 89.0, false, false, {}});
    v.field("tilt_azimuth_deg", tilt_azimuth_deg, "direction of ascent from +x towards +y");
    v.field("dtm_path", dtm_path, "GDAL raster (GeoTIFF, PDS3 .IMG)");
    v.field("dtm_band", dtm_band, "raster band, from 1", Check::atLeast(1));
    v.field("dtm_nodata_fill_m", dtm_nodata_fill_m, "height where the DTM has no valid post, m");
    v.field("dtm_center", dtm_center, "put the raster centre at the world origin");
  }
};

}  // namespace sirvio::sim

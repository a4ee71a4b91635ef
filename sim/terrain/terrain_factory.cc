#include "sim/terrain/terrain_factory.h"

#include <cmath>

#include "core/error.h"
#include "sim/terrain/canyon_terrain.h"
#include "sim/terrain/dtm_terrain.h"
#include "sim/terrain/flat_terrain.h"
#include "sim/terrain/tilted_plane_terrain.h"

namespace sirvio::sim {

std::shared_ptr<const Terrain> makeTerrain(const TerrainOptions& options) {
  if (!(options.size_m > 0.0) || !std::isfinite(options.size_m))
    throw Error("", 0, "sim.terrain.size_m must be positive");
  if (options.type == "canyon") return makeCanyonTerrain(options);
  if (options.type == "flat") return std::make_shared<FlatTerrain>(options.flat_height_m, options.size_m);
  if (options.type == "tilted")
    return std::make_shared<TiltedPlaneTerrain>(options.tilt_point,
                                                options.tilt_slope_deg * M_PI / 180.0,
                                                options.tilt_azimuth_deg * M_PI / 180.0,
                                                options.size_m);
  if (options.type == "dtm") return DtmTerrain::load(options);
  throw Error("", 0,
              "sim.terrain.type: unknown terrain type '" + options.type +
                  "' (known: canyon, flat, tilted, dtm)");
}

}  // namespace sirvio::sim

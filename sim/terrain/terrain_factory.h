#pragma once

#include <memory>

#include "sim/terrain/terrain.h"
#include "sim/terrain/terrain_options.h"

namespace sirvio::sim {

// Builds the terrain options.type names; throws sirvio::Error for an unknown type, bad
// parameters or an unreadable DTM (naming the file).
std::shared_ptr<const Terrain> makeTerrain(const TerrainOptions& options);

}  // namespace sirvio::sim

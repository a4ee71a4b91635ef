#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "core/pinhole_camera.h"
#include "sim/terrain/terrain.h"

namespace sirvio::sim {

// A mesh vertex in the image: where it projects and what shading needs.
struct ScreenVertex {
  double u = 0.0, v = 0.0;  // pixel coordinates (through the camera's distortion)
  double inv_z = 0.0;       // 1 / depth along C's optical axis; 0: behind the camera
  float nx = 0.f, ny = 0.f, nz = 1.f;  // unit surface normal in W
};

struct ViewMeshOptions {
  double cell_pixels = 2.0;  // target size of a mesh cell in the image
  int patch_cells = 16;      // a leaf patch is patch_cells × patch_cells cells
};

// A view-dependent level-of-detail triangle mesh of a terrain for one camera pose
// (geometry clipmaps without the clipmap: a quadtree over the terrain's square, refined
// until a patch's cells project to about cell_pixels at the patch's nearest distance, with
// the patches outside the view frustum culled). A vertex samples surfaceAtScale() for the
// footprint of a pixel at its own distance, a function of (x, y) and the camera alone, so
// patches that share a vertex agree on it; where neighbouring patches differ in level, skirts
// hanging below the edges close the T-junction cracks (a skirt lies below the surface, so it
// can only show through a crack).
class TerrainViewMesh {
 public:
  static TerrainViewMesh build(const Terrain& terrain, const PinholeCamera& camera,
                               const Eigen::Isometry3d& T_WC, const ViewMeshOptions& options,
                               int threads);

  const std::vector<ScreenVertex>& vertices() const { return vertices_; }
  const std::vector<std::array<uint32_t, 3>>& triangles() const { return triangles_; }
  int patches() const { return patches_; }

 private:
  std::vector<ScreenVertex> vertices_;
  std::vector<std::array<uint32_t, 3>> triangles_;
  int patches_ = 0;
};

}  // namespace sirvio::sim

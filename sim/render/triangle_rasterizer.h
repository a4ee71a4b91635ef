#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "sim/render/terrain_view_mesh.h"

namespace sirvio::sim {

// The nearest surface at each pixel after rasterizing a view mesh (a z-buffer).
struct SurfaceBuffer {
  int width = 0, height = 0;
  std::vector<double> inv_z;      // 1 / depth along the optical axis; 0: nothing drawn
  std::vector<float> nx, ny, nz;  // interpolated vertex normals (not normalized)

  SurfaceBuffer() = default;
  SurfaceBuffer(int w, int h) { reset(w, h); }
  // w × h pixels with nothing drawn (the storage is kept, so a buffer serves many frames).
  void reset(int w, int h);
  size_t index(int u, int v) const { return static_cast<size_t>(v) * width + u; }
};

// Draws the triangles into rows [row_begin, row_end) of `buffer`, sampling each pixel at its
// centre (integer u, v, where the ray caster's pixel rays go) and keeping the nearest
// surface (largest 1/z, which is affine in the image for a planar triangle). Ties go to the
// earlier triangle, so row bands drawn by separate threads give the same buffer as one pass.
void rasterizeTriangles(const std::vector<ScreenVertex>& vertices,
                        const std::vector<std::array<uint32_t, 3>>& triangles, int row_begin,
                        int row_end, SurfaceBuffer* buffer);

}  // namespace sirvio::sim

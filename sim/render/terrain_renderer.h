#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "core/pinhole_camera.h"
#include "sim/render/render_options.h"
#include "sim/terrain/terrain.h"

namespace sirvio::sim {

class Albedo;

// Terrain renderer: a view-dependent level-of-detail mesh of the terrain (cells of about
// mesh_cell_px pixels, sampling the surface intersectAtScale() resolves) is rasterized into a
// z-buffer, then each pixel's point on its own ray is shaded Lambertian under the sun, times a
// procedural world-space albedo band-limited to the pixel's footprint. Noise-free; the same
// inputs give the same bytes for any thread count.
class TerrainRenderer {
 public:
  TerrainRenderer(std::shared_ptr<const Terrain> terrain, const RenderOptions& options);
  ~TerrainRenderer();

  // 8-bit grey image (CV_8UC1, camera.height() x camera.width()) seen from T_WC (camera
  // frame C into world W; C: x right, y down, z optical axis). A ray that misses the terrain
  // is black. depth, when given, receives CV_64FC1 distances along each ray (0 for a miss).
  cv::Mat render(const PinholeCamera& camera, const Eigen::Isometry3d& T_WC,
                 cv::Mat* depth = nullptr) const;

  // The terrain point seen at pixel uv, by casting the pixel's ray through
  // intersectAtScale(): the exact surface the mesh approximates (within a small fraction of
  // a pixel footprint away from occlusion edges), if any.
  std::optional<TerrainHit> pixelHit(const PinholeCamera& camera, const Eigen::Isometry3d& T_WC,
                                     const Eigen::Vector2d& uv) const;

  const RenderOptions& options() const { return options_; }
  const Terrain& terrain() const { return *terrain_; }

 private:
  std::shared_ptr<const Terrain> terrain_;
  RenderOptions options_;
  std::unique_ptr<const Albedo> albedo_;
  Eigen::Vector3d sun_W_;

  // Normalized bearings b = [x, y, 1] of every pixel of the last camera, undistorted once,
  // with |b|² and |b| (the per-pixel ray direction is R_WC·b/|b|).
  struct PixelBearings {
    int width = 0, height = 0;
    double fx = 0, fy = 0, cx = 0, cy = 0, k1 = 0, k2 = 0, p1 = 0, p2 = 0;
    std::vector<double> x, y, b2, norm;
  };
  std::shared_ptr<const PixelBearings> bearings(const PinholeCamera& camera) const;
  mutable std::mutex bearings_mutex_;
  mutable std::shared_ptr<const PixelBearings> bearings_;
};

}  // namespace sirvio::sim

#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>

#include "core/pinhole_camera.h"
#include "sim/render_options.h"
#include "sim/terrain.h"

namespace sirvio::sim {

class Albedo;

// Ray-casting renderer: each pixel's ray meets the terrain at its first hit (exact
// occlusion), is shaded Lambertian under the sun, times a procedural world-space albedo
// band-limited to the pixel's footprint. Noise-free; the same inputs give the same bytes for
// any thread count.
class TerrainRenderer {
 public:
  TerrainRenderer(std::shared_ptr<const Terrain> terrain, const RenderOptions& options);
  ~TerrainRenderer();

  // 8-bit grey image (CV_8UC1, camera.height() x camera.width()) seen from T_WC (camera
  // frame C into world W; C: x right, y down, z optical axis). A ray that misses the terrain
  // is black. depth, when given, receives CV_64FC1 distances along each ray (0 for a miss).
  cv::Mat render(const PinholeCamera& camera, const Eigen::Isometry3d& T_WC,
                 cv::Mat* depth = nullptr) const;

  // The terrain point seen at pixel uv (the ray the renderer casts), if any.
  std::optional<TerrainHit> pixelHit(const PinholeCamera& camera, const Eigen::Isometry3d& T_WC,
                                     const Eigen::Vector2d& uv) const;

  const RenderOptions& options() const { return options_; }
  const Terrain& terrain() const { return *terrain_; }

 private:
  std::shared_ptr<const Terrain> terrain_;
  RenderOptions options_;
  std::unique_ptr<const Albedo> albedo_;
  Eigen::Vector3d sun_W_;
};

}  // namespace sirvio::sim

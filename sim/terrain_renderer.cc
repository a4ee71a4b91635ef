#include "sim/terrain_renderer.h"

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include "core/error.h"
#include "sim/albedo.h"

namespace sirvio::sim {
namespace {

constexpr double kMaxRayLength = 1e7;  // m; far beyond any terrain the simulator builds

}  // namespace

TerrainRenderer::TerrainRenderer(std::shared_ptr<const Terrain> terrain,
                                 const RenderOptions& options)
    : terrain_(std::move(terrain)), options_(options) {
  if (!terrain_) throw Error("renderer: no terrain");
  if (!(options.sun_elevation_deg > 0.0 && options.sun_elevation_deg <= 90.0))
    throw Error("", 0, "sim.render.sun_elevation_deg must lie in (0, 90]");
  if (options.threads < 1) throw Error("", 0, "sim.render.threads must be at least 1");
  if (!(options.exposure > 0.0)) throw Error("", 0, "sim.render.exposure must be positive");
  const double az = options.sun_azimuth_deg * M_PI / 180.0;
  const double el = options.sun_elevation_deg * M_PI / 180.0;
  sun_W_ = Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  albedo_ = std::make_unique<Albedo>(options.albedo, sun_W_);
}

TerrainRenderer::~TerrainRenderer() = default;

std::optional<TerrainHit> TerrainRenderer::pixelHit(const PinholeCamera& camera,
                                                    const Eigen::Isometry3d& T_WC,
                                                    const Eigen::Vector2d& uv) const {
  const Eigen::Vector3d b_C = camera.unproject(uv);
  // A pixel subtends about cos²θ / f radians at angle θ off the axis: |b|² = 1 / cos²θ.
  const double footprint_per_metre = 1.0 / (camera.fx() * b_C.squaredNorm());
  const Eigen::Vector3d d_W = (T_WC.linear() * b_C).normalized();
  return terrain_->intersectAtScale(T_WC.translation(), d_W, kMaxRayLength, footprint_per_metre);
}

cv::Mat TerrainRenderer::render(const PinholeCamera& camera, const Eigen::Isometry3d& T_WC,
                                cv::Mat* depth) const {
  const int W = camera.width(), H = camera.height();
  cv::Mat image(H, W, CV_8UC1, cv::Scalar(0));
  if (depth) depth->create(H, W, CV_64FC1);
  const Eigen::Matrix3d R_WC = T_WC.linear();
  const Eigen::Vector3d p_WC = T_WC.translation();
  const double inv_sun_z = 1.0 / sun_W_.z();
  const double ambient = options_.ambient;
  const double gain = 255.0 * options_.exposure;

  auto renderRow = [&](int v) {
    uint8_t* row = image.ptr<uint8_t>(v);
    double* drow = depth ? depth->ptr<double>(v) : nullptr;
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector3d b_C = camera.unproject(Eigen::Vector2d(u, v));
      const double footprint_per_metre = 1.0 / (camera.fx() * b_C.squaredNorm());
      const Eigen::Vector3d d_W = (R_WC * b_C).normalized();
      const auto hit = terrain_->intersectAtScale(p_WC, d_W, kMaxRayLength, footprint_per_metre);
      if (!hit) {
        if (drow) drow[u] = 0.0;
        continue;
      }
      if (drow) drow[u] = hit->distance;
      const Eigen::Vector3d& n = hit->normal;
      // A pixel's footprint on the ground stretches as the surface turns away from the ray.
      const double footprint = hit->distance * footprint_per_metre /
                               std::max(std::fabs(n.dot(d_W)), 0.2);
      const double albedo = albedo_->value(hit->point.x(), hit->point.y(), footprint);
      // Lambertian, normalized so that level ground under the sun has radiance = albedo.
      const double lambert = std::max(0.0, n.dot(sun_W_)) * inv_sun_z;
      const double radiance = albedo * (ambient + (1.0 - ambient) * lambert);
      row[u] = static_cast<uint8_t>(std::clamp(gain * radiance + 0.5, 0.0, 255.0));
    }
  };

  const int threads = std::min(options_.threads, H);
  if (threads <= 1) {
    for (int v = 0; v < H; ++v) renderRow(v);
  } else {
    // Interleaved rows balance near and far parts of the image; pixels are independent, so
    // the bytes do not depend on the thread count.
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        for (int v = t; v < H; v += threads) renderRow(v);
      });
    for (auto& th : pool) th.join();
  }
  return image;
}

}  // namespace sirvio::sim

#include "sim/render/terrain_renderer.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <thread>
#include <vector>

#include "core/error.h"
#include "sim/render/albedo.h"
#include "sim/render/shading_kernel.h"
#include "sim/render/terrain_view_mesh.h"
#include "sim/render/triangle_rasterizer.h"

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

std::shared_ptr<const TerrainRenderer::PixelBearings> TerrainRenderer::bearings(
    const PinholeCamera& camera) const {
  const RadTanDistortion& d = camera.distortion();
  std::lock_guard<std::mutex> lock(bearings_mutex_);
  if (bearings_ && bearings_->width == camera.width() && bearings_->height == camera.height() &&
      bearings_->fx == camera.fx() && bearings_->fy == camera.fy() &&
      bearings_->cx == camera.cx() && bearings_->cy == camera.cy() && bearings_->k1 == d.k1 &&
      bearings_->k2 == d.k2 && bearings_->p1 == d.p1 && bearings_->p2 == d.p2)
    return bearings_;
  auto table = std::make_shared<PixelBearings>();
  *table = {camera.width(), camera.height(), camera.fx(), camera.fy(), camera.cx(), camera.cy(),
            d.k1, d.k2, d.p1, d.p2, {}, {}, {}, {}};
  const size_t n = static_cast<size_t>(camera.width()) * camera.height();
  table->x.resize(n);
  table->y.resize(n);
  table->b2.resize(n);
  table->norm.resize(n);
  for (int v = 0; v < camera.height(); ++v)
    for (int u = 0; u < camera.width(); ++u) {
      const Eigen::Vector3d b = camera.unproject(Eigen::Vector2d(u, v));
      const size_t k = static_cast<size_t>(v) * camera.width() + u;
      table->x[k] = b.x();
      table->y[k] = b.y();
      // As the shading would compute them from [x, y, 1], so the table changes no bit.
      table->b2[k] = Eigen::Vector3d(b.x(), b.y(), 1.0).squaredNorm();
      table->norm[k] = std::sqrt(table->b2[k]);
    }
  bearings_ = table;
  return bearings_;
}

cv::Mat TerrainRenderer::render(const PinholeCamera& camera, const Eigen::Isometry3d& T_WC,
                                cv::Mat* depth) const {
  const int W = camera.width(), H = camera.height();
  cv::Mat image(H, W, CV_8UC1, cv::Scalar(0));
  if (depth) depth->create(H, W, CV_64FC1);
  const int threads = std::max(1, std::min(options_.threads, H));
  auto parallel = [threads](int n, const std::function<void(int, int)>& job) {
    // Contiguous chunks [t·n/T, (t+1)·n/T): every item's result is independent of the split.
    if (threads == 1) return job(0, n);
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back(job, t * n / threads, (t + 1) * n / threads);
    for (auto& th : pool) th.join();
  };

  ViewMeshOptions mesh_options;
  mesh_options.cell_pixels = options_.mesh_cell_px;
  const TerrainViewMesh mesh =
      TerrainViewMesh::build(*terrain_, camera, T_WC, mesh_options, threads);
  // One z-buffer per calling thread, kept between frames (render() may run concurrently).
  // Worker threads reach it through this reference (a thread_local name would be their own).
  thread_local SurfaceBuffer scratch;
  SurfaceBuffer& surface = scratch;
  surface.reset(W, H);
  parallel(H, [&](int v0, int v1) {
    rasterizeTriangles(mesh.vertices(), mesh.triangles(), v0, v1, &surface);
  });

  const auto rays = bearings(camera);
  shading_kernel::View view;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) view.R_WC[3 * r + c] = T_WC.linear()(r, c);
    view.p_WC[r] = T_WC.translation()[r];
    view.sun_W[r] = sun_W_[r];
  }
  view.inv_fx = 1.0 / camera.fx();
  view.inv_sun_z = 1.0 / sun_W_.z();
  const double ambient = options_.ambient;
  const double gain = 255.0 * options_.exposure;

  auto shadeRow = [&](int v) {
    uint8_t* row = image.ptr<uint8_t>(v);
    double* drow = depth ? depth->ptr<double>(v) : nullptr;
    // The whole row's geometry in one vectorized pass (drawn or not), then its drawn pixels
    // gathered for one albedo batch. The scratch rows are sized once per thread.
    thread_local std::vector<int> column;
    thread_local std::vector<double> x, y, distance, footprint, albedo, lambert;
    if (column.size() < static_cast<size_t>(W)) {
      for (auto* a : {&x, &y, &distance, &footprint, &albedo, &lambert}) a->resize(W);
      column.resize(W);
    }
    const size_t k0 = surface.index(0, v);
    const double* inv_z = &surface.inv_z[k0];
    shading_kernel::shadeRow(view, &rays->x[k0], &rays->y[k0], &rays->b2[k0], &rays->norm[k0],
                             inv_z, &surface.nx[k0], &surface.ny[k0], &surface.nz[k0], x.data(),
                             y.data(), distance.data(), footprint.data(), lambert.data(), W);
    int drawn = 0;
    for (int u = 0; u < W; ++u) {
      const bool hit = inv_z[u] > 0.0;
      if (drow) drow[u] = hit ? distance[u] : 0.0;
      if (!hit) continue;
      column[drawn] = u;
      x[drawn] = x[u];
      y[drawn] = y[u];
      footprint[drawn] = footprint[u];
      lambert[drawn] = lambert[u];
      ++drawn;
    }
    albedo_->values(x.data(), y.data(), footprint.data(), albedo.data(), drawn);
    for (int i = 0; i < drawn; ++i) {
      const double radiance = albedo[i] * (ambient + (1.0 - ambient) * lambert[i]);
      row[column[i]] = static_cast<uint8_t>(std::clamp(gain * radiance + 0.5, 0.0, 255.0));
    }
  };
  parallel(H, [&](int v0, int v1) {
    for (int v = v0; v < v1; ++v) shadeRow(v);
  });
  return image;
}

}  // namespace sirvio::sim

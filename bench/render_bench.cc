// Frames per second of the terrain renderer at 640×480 (the MAHD camera) over the default
// canyon terrain, looking straight down from 12000 m and from 200 m above the ground, with 1
// and 2 threads; and the image noise the simulator adds to every rendered frame (a Monte
// Carlo run's render_s is both, docs/monte_carlo.md).
#include <benchmark/benchmark.h>

#include <memory>

#include "core/sensor_options.h"
#include "sim/render/terrain_renderer.h"
#include "sim/render/terrain_view_mesh.h"
#include "sim/render/triangle_rasterizer.h"
#include "sim/sensors/image_noise.h"
#include "sim/terrain/terrain_factory.h"

namespace {

using sirvio::sim::Terrain;

std::shared_ptr<const Terrain> canyon() {
  static const auto terrain = sirvio::sim::makeTerrain(sirvio::sim::TerrainOptions{});
  return terrain;
}

// Nadir camera: C's z axis along -z of W, x along +x, y along -y.
Eigen::Isometry3d nadir(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

void BM_Render(benchmark::State& state) {
  const double altitude = static_cast<double>(state.range(0));
  sirvio::sim::RenderOptions options;
  options.threads = static_cast<int>(state.range(1));
  const auto terrain = canyon();
  const sirvio::sim::TerrainRenderer renderer(terrain, options);
  const sirvio::PinholeCamera camera = sirvio::CameraOptions{}.camera();
  // A spot on the canyon floor, walls in view from 12 km (the descent of docs/sim.md).
  const double x = 15000.0, y = -3000.0;
  double step = 0.0;
  int drawn = 0;
  for (auto _ : state) {
    // Move a little each frame, as in a descent, so nothing is cached between frames.
    const double px = x + step, py = y + 0.5 * step;
    step += 3.0;
    const cv::Mat image =
        renderer.render(camera, nadir(px, py, terrain->height(px, py) + altitude));
    benchmark::DoNotOptimize(image.data);
    drawn = cv::countNonZero(image);
  }
  state.counters["drawn_px"] = drawn;
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                             benchmark::Counter::kIsRate);
}

// The renderer's geometry stages alone: building the view mesh (vertex surface samples and
// projection) and rasterizing it into the z-buffer; shading is the rest of BM_Render.
void BM_ViewMesh(benchmark::State& state) {
  const double altitude = static_cast<double>(state.range(0));
  const auto terrain = canyon();
  const sirvio::PinholeCamera camera = sirvio::CameraOptions{}.camera();
  const double x = 15000.0, y = -3000.0;
  double step = 0.0;
  size_t vertices = 0, triangles = 0;
  for (auto _ : state) {
    const double px = x + step, py = y + 0.5 * step;
    step += 3.0;
    const auto mesh = sirvio::sim::TerrainViewMesh::build(
        *terrain, camera, nadir(px, py, terrain->height(px, py) + altitude), {}, 1);
    vertices = mesh.vertices().size();
    triangles = mesh.triangles().size();
    benchmark::DoNotOptimize(mesh.vertices().data());
  }
  state.counters["vertices"] = static_cast<double>(vertices);
  state.counters["triangles"] = static_cast<double>(triangles);
}

void BM_Rasterize(benchmark::State& state) {
  const double altitude = static_cast<double>(state.range(0));
  const auto terrain = canyon();
  const sirvio::PinholeCamera camera = sirvio::CameraOptions{}.camera();
  const double x = 15000.0, y = -3000.0;
  const auto mesh = sirvio::sim::TerrainViewMesh::build(
      *terrain, camera, nadir(x, y, terrain->height(x, y) + altitude), {}, 1);
  sirvio::sim::SurfaceBuffer buffer;
  for (auto _ : state) {
    buffer.reset(camera.width(), camera.height());
    sirvio::sim::rasterizeTriangles(mesh.vertices(), mesh.triangles(), 0, camera.height(),
                                    &buffer);
    benchmark::DoNotOptimize(buffer.inv_z.data());
  }
}

// Gaussian grey-level noise (sim.noise.image_sigma = 1) on one 640×480 frame: one normal draw
// per pixel.
void BM_ImageNoise(benchmark::State& state) {
  const sirvio::PinholeCamera camera = sirvio::CameraOptions{}.camera();
  const cv::Mat clean(camera.height(), camera.width(), CV_8UC1, cv::Scalar(120));
  const sirvio::sim::ImageNoise noise(1.0, 7);
  uint64_t frame = 0;
  cv::Mat image;
  for (auto _ : state) {
    clean.copyTo(image);
    noise.apply(image, frame++);
    benchmark::DoNotOptimize(image.data);
  }
}

}  // namespace

BENCHMARK(BM_ImageNoise)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ViewMesh)->ArgName("altitude_m")->Arg(12000)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Rasterize)->ArgName("altitude_m")->Arg(12000)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render)
    ->ArgNames({"altitude_m", "threads"})
    ->Args({12000, 1})
    ->Args({200, 1})
    ->Args({12000, 2})
    ->Args({200, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();

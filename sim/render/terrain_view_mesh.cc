#include "sim/render/terrain_view_mesh.h"

#include <algorithm>
#include <cmath>
#include <thread>
#include <unordered_map>

#include "core/error.h"

namespace sirvio::sim {
namespace {

constexpr double kNearPlane = 0.1;  // m: vertices closer to the camera plane are dropped
constexpr int kMaxLevel = 28;       // quadtree depth limit (keys hold 29-bit indices)
constexpr double kMinCell = 1e-3;   // m: no mesh cell is refined below this
// Skirt depth in cells of the patch: deeper than any height difference between a patch
// edge and a neighbour's edge of another level (an interpolation error of the band-limited
// surface, under half a cell: on 105 canyon views from 40 m to 12 km, tilted up to 69°,
// half-cell skirts close every crack that quarter-cell ones leave, docs/sim.md). Four times
// that; a deeper skirt only adds pixels for the z-buffer to reject.
constexpr double kSkirtCells = 2.0;

struct Node {
  int level;
  int64_t i, j;
  int cells = 0;  // per side, for a leaf
};

uint64_t key(int level, int64_t i, int64_t j) {
  return (static_cast<uint64_t>(level) << 58) | (static_cast<uint64_t>(i) << 29) |
         static_cast<uint64_t>(j);
}

// The view volume as half-spaces through the camera centre in C (x·z_ratio bounds), with the
// image's normalized extent found by unprojecting its border (distortion included).
struct Frustum {
  double x_lo = 0.0, x_hi = 0.0, y_lo = 0.0, y_hi = 0.0;

  explicit Frustum(const PinholeCamera& camera) {
    const double W = camera.width(), H = camera.height(), margin = 2.0;
    x_lo = y_lo = std::numeric_limits<double>::max();
    x_hi = y_hi = std::numeric_limits<double>::lowest();
    auto add = [&](double u, double v) {
      const Eigen::Vector3d b = camera.unproject(Eigen::Vector2d(u, v));
      x_lo = std::min(x_lo, b.x());
      x_hi = std::max(x_hi, b.x());
      y_lo = std::min(y_lo, b.y());
      y_hi = std::max(y_hi, b.y());
    };
    for (double s = 0.0; s <= 1.0; s += 1.0 / 64.0) {
      add(-margin + s * (W - 1 + 2 * margin), -margin);
      add(-margin + s * (W - 1 + 2 * margin), H - 1 + margin);
      add(-margin, -margin + s * (H - 1 + 2 * margin));
      add(W - 1 + margin, -margin + s * (H - 1 + 2 * margin));
    }
  }

  // True when every corner lies outside one bounding half-space (so the box does).
  bool culls(const std::array<Eigen::Vector3d, 8>& c) const {
    auto allOutside = [&](auto outside) {
      for (const auto& p : c)
        if (!outside(p)) return false;
      return true;
    };
    return allOutside([](const Eigen::Vector3d& p) { return p.z() < kNearPlane; }) ||
           allOutside([&](const Eigen::Vector3d& p) { return p.x() < x_lo * p.z(); }) ||
           allOutside([&](const Eigen::Vector3d& p) { return p.x() > x_hi * p.z(); }) ||
           allOutside([&](const Eigen::Vector3d& p) { return p.y() < y_lo * p.z(); }) ||
           allOutside([&](const Eigen::Vector3d& p) { return p.y() > y_hi * p.z(); });
  }

  // Within the frustum widened by a tenth of its size: where the distortion polynomial is
  // still one-to-one for any camera the simulator uses.
  bool nearView(const Eigen::Vector3d& p) const {
    if (!(p.z() > kNearPlane)) return false;
    const double x = p.x() / p.z(), y = p.y() / p.z();
    const double mx = 0.1 * (x_hi - x_lo), my = 0.1 * (y_hi - y_lo);
    return x > x_lo - mx && x < x_hi + mx && y > y_lo - my && y < y_hi + my;
  }
};

struct View {
  const Terrain& terrain;
  const PinholeCamera& camera;
  Eigen::Matrix3d R_CW;
  Eigen::Vector3d p_WC;
  Frustum frustum;
  bool distorted;
  Eigen::AlignedBox2d bounds;
  Eigen::Vector2d origin;  // of the quadtree's root square
  double side;             // of the root square

  Eigen::AlignedBox2d nodeBox(int level, int64_t i, int64_t j) const {
    const double S = side / static_cast<double>(int64_t{1} << level);
    const Eigen::Vector2d lo = origin + Eigen::Vector2d(i * S, j * S);
    return Eigen::AlignedBox2d(lo, lo + Eigen::Vector2d(S, S)).intersection(bounds);
  }

  ScreenVertex project(const Eigen::Vector3d& p_W, const Eigen::Vector3d& n_W) const {
    ScreenVertex sv;
    sv.nx = static_cast<float>(n_W.x());
    sv.ny = static_cast<float>(n_W.y());
    sv.nz = static_cast<float>(n_W.z());
    const Eigen::Vector3d p_C = R_CW * (p_W - p_WC);
    if (!(p_C.z() > kNearPlane) || (distorted && !frustum.nearView(p_C))) return sv;
    Eigen::Vector2d uv;
    if (!camera.project(p_C, &uv)) return sv;
    sv.u = uv.x();
    sv.v = uv.y();
    sv.inv_z = 1.0 / p_C.z();
    return sv;
  }
};

// Leaves of the level-of-detail quadtree, depth first (a deterministic order).
std::vector<Node> selectPatches(const View& view, const ViewMeshOptions& options) {
  std::vector<Node> leaves, stack{{0, 0, 0}};
  const double fx = view.camera.fx();
  while (!stack.empty()) {
    const Node n = stack.back();
    stack.pop_back();
    const Eigen::AlignedBox2d box = view.nodeBox(n.level, n.i, n.j);
    if (box.isEmpty()) continue;
    double lo, hi;
    view.terrain.heightRange(box, &lo, &hi);
    std::array<Eigen::Vector3d, 8> corners;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d p_W((k & 1) ? box.max().x() : box.min().x(),
                                (k & 2) ? box.max().y() : box.min().y(), (k & 4) ? hi : lo);
      corners[k] = view.R_CW * (p_W - view.p_WC);
    }
    if (view.frustum.culls(corners)) continue;
    // Nearest distance from the camera to the node's box bounds how large its cells look.
    const Eigen::Vector3d nearest(std::clamp(view.p_WC.x(), box.min().x(), box.max().x()),
                                  std::clamp(view.p_WC.y(), box.min().y(), box.max().y()),
                                  std::clamp(view.p_WC.z(), lo, hi));
    const double distance = std::max((nearest - view.p_WC).norm(), kNearPlane);
    const double cell =
        view.side / static_cast<double>(int64_t{1} << n.level) / options.patch_cells;
    if (n.level < kMaxLevel && cell > kMinCell && fx * cell > options.cell_pixels * distance) {
      for (int c = 3; c >= 0; --c)
        stack.push_back({n.level + 1, 2 * n.i + (c & 1), 2 * n.j + (c >> 1)});
    } else {
      // A leaf is small against its distance (a tenth of it at the default options), so its
      // cells all look about as large as at its nearest point: as many cells as make that
      // cell_pixels, instead of the power of two above, keep the mesh near the ideal size.
      Node leaf = n;
      const double needed = fx * cell * options.patch_cells / (options.cell_pixels * distance);
      leaf.cells = std::clamp(static_cast<int>(std::ceil(needed)), 1, options.patch_cells);
      leaves.push_back(leaf);
    }
  }
  return leaves;
}

// Vertices and triangles of consecutive patches, indices into its own vertices.
struct PatchMesh {
  std::vector<ScreenVertex> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
};

// Appends the patch of leaf n to `mesh`.
void meshPatch(const View& view, const Node& n,
               const std::unordered_map<uint64_t, int>& leaf_cells, PatchMesh& mesh) {
  const int P = n.cells;
  // Vertex (a, b) sits at the root origin plus integer multiples of the cell, so a neighbour
  // of the same level and cell count computes the bits of a shared vertex identically.
  const double cell = view.side / static_cast<double>(int64_t{1} << n.level) / P;
  const int64_t i0 = n.i * P, j0 = n.j * P;
  const double fx = view.camera.fx();
  const int row = P + 1;
  const size_t count = static_cast<size_t>(row) * row;
  thread_local std::vector<double> xs, ys, footprints;
  thread_local std::vector<SurfaceSample> samples;
  xs.resize(count);
  ys.resize(count);
  footprints.resize(count);
  samples.resize(count);
  for (int b = 0; b <= P; ++b)
    for (int a = 0; a <= P; ++a) {
      const size_t k = static_cast<size_t>(b) * row + a;
      xs[k] = std::clamp(view.origin.x() + static_cast<double>(i0 + a) * cell,
                         view.bounds.min().x(), view.bounds.max().x());
      ys[k] = std::clamp(view.origin.y() + static_cast<double>(j0 + b) * cell,
                         view.bounds.min().y(), view.bounds.max().y());
      // The pixel footprint at the vertex's coarse position, fp = z² / (fx·|p_C|) (a pixel
      // subtends cos²θ / fx rad): a function of (x, y) and the camera alone.
      const Eigen::Vector3d p0_C =
          view.R_CW *
          (Eigen::Vector3d(xs[k], ys[k], view.terrain.coarseHeight(xs[k], ys[k])) - view.p_WC);
      footprints[k] = p0_C.z() > kNearPlane ? p0_C.z() * p0_C.z() / (fx * p0_C.norm()) : cell;
    }
  view.terrain.surfacesAtScale(xs.data(), ys.data(), footprints.data(), samples.data(),
                               static_cast<int>(count));
  thread_local std::vector<Eigen::Vector3d> points;
  points.resize(count);
  // Indices below are the patch's own, from `base` on in the mesh.
  const uint32_t base = static_cast<uint32_t>(mesh.vertices.size());
  mesh.vertices.resize(base + count);
  ScreenVertex* grid = &mesh.vertices[base];
  for (size_t k = 0; k < count; ++k) {
    points[k] = Eigen::Vector3d(xs[k], ys[k], samples[k].height);
    grid[k] = view.project(points[k], samples[k].normal);
  }
  auto valid = [&](uint32_t k) { return mesh.vertices[base + k].inv_z > 0.0; };
  auto addTriangle = [&](uint32_t a, uint32_t b, uint32_t c) {
    if (valid(a) && valid(b) && valid(c)) mesh.triangles.push_back({base + a, base + b, base + c});
  };
  for (int b = 0; b < P; ++b)
    for (int a = 0; a < P; ++a) {
      const uint32_t v00 = b * row + a, v10 = v00 + 1, v01 = v00 + row, v11 = v01 + 1;
      addTriangle(v00, v10, v11);
      addTriangle(v00, v11, v01);
    }
  // Skirts on the edges whose neighbour is not a leaf of the same level and cell count (its
  // vertices differ), except on the terrain's border.
  const int64_t cells_per_side = int64_t{1} << n.level;
  const struct {
    int64_t di, dj;
    int a0, b0, da, db;
  } edges[4] = {{-1, 0, 0, 0, 0, 1}, {1, 0, P, 0, 0, 1}, {0, -1, 0, 0, 1, 0}, {0, 1, 0, P, 1, 0}};
  for (const auto& e : edges) {
    const int64_t ni = n.i + e.di, nj = n.j + e.dj;
    if (ni < 0 || nj < 0 || ni >= cells_per_side || nj >= cells_per_side) continue;
    if (view.nodeBox(n.level, ni, nj).isEmpty()) continue;
    const auto neighbour = leaf_cells.find(key(n.level, ni, nj));
    if (neighbour != leaf_cells.end() && neighbour->second == P) continue;
    const uint32_t first = static_cast<uint32_t>(mesh.vertices.size() - base);
    for (int t = 0; t <= P; ++t) {
      const size_t k = static_cast<size_t>(e.b0 + t * e.db) * row + (e.a0 + t * e.da);
      // A copy: the push_back below may move the vertices.
      const ScreenVertex top = mesh.vertices[base + k];
      mesh.vertices.push_back(view.project(points[k] - Eigen::Vector3d(0, 0, kSkirtCells * cell),
                                           Eigen::Vector3d(top.nx, top.ny, top.nz)));
    }
    for (int t = 0; t < P; ++t) {
      const uint32_t k0 = (e.b0 + t * e.db) * row + (e.a0 + t * e.da);
      const uint32_t k1 = (e.b0 + (t + 1) * e.db) * row + (e.a0 + (t + 1) * e.da);
      addTriangle(k0, k1, first + t + 1);
      addTriangle(k0, first + t + 1, first + t);
    }
  }
}

}  // namespace

TerrainViewMesh TerrainViewMesh::build(const Terrain& terrain, const PinholeCamera& camera,
                                       const Eigen::Isometry3d& T_WC,
                                       const ViewMeshOptions& options, int threads) {
  if (options.patch_cells < 1 || !(options.cell_pixels > 0.0))
    throw Error("view mesh: patch_cells and cell_pixels must be positive");
  const Eigen::AlignedBox2d bounds = terrain.bounds();
  const View view{terrain,
                  camera,
                  T_WC.linear().transpose(),
                  T_WC.translation(),
                  Frustum(camera),
                  !camera.distortion().isZero(),
                  bounds,
                  bounds.min(),
                  bounds.sizes().maxCoeff()};
  const std::vector<Node> leaves = selectPatches(view, options);
  std::unordered_map<uint64_t, int> leaf_cells;
  leaf_cells.reserve(2 * leaves.size());
  for (const Node& n : leaves) leaf_cells.emplace(key(n.level, n.i, n.j), n.cells);

  // Thread t meshes the leaves [t·n/T, (t+1)·n/T) in order into its own part; the parts,
  // joined in order, are the mesh whatever T is. One thread writes the mesh itself.
  const size_t n = leaves.size();
  const int pool_size = std::max(1, std::min<int>(threads, static_cast<int>(n)));
  std::vector<PatchMesh> parts(pool_size);
  auto work = [&](int t) {
    PatchMesh& part = parts[t];
    const size_t begin = t * n / pool_size, end = (t + 1) * n / pool_size;
    // Room for the patches' grids and two skirts each: few parts grow past it.
    size_t cells = 0, vertices = 0;
    for (size_t k = begin; k < end; ++k) {
      const size_t P = static_cast<size_t>(leaves[k].cells);
      cells += P * P;
      vertices += (P + 1) * (P + 3);
    }
    part.vertices.reserve(vertices);
    part.triangles.reserve(2 * cells + 4 * (vertices - cells));
    for (size_t k = begin; k < end; ++k) meshPatch(view, leaves[k], leaf_cells, part);
  };
  if (pool_size == 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < pool_size; ++t) pool.emplace_back(work, t);
    for (auto& th : pool) th.join();
  }

  TerrainViewMesh mesh;
  mesh.patches_ = static_cast<int>(n);
  mesh.vertices_ = std::move(parts[0].vertices);
  mesh.triangles_ = std::move(parts[0].triangles);
  for (int t = 1; t < pool_size; ++t) {
    const uint32_t offset = static_cast<uint32_t>(mesh.vertices_.size());
    mesh.vertices_.insert(mesh.vertices_.end(), parts[t].vertices.begin(),
                          parts[t].vertices.end());
    for (const auto& tri : parts[t].triangles)
      mesh.triangles_.push_back({tri[0] + offset, tri[1] + offset, tri[2] + offset});
  }
  return mesh;
}

}  // namespace sirvio::sim

#include "sim/render/terrain_view_mesh.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/sensor_options.h"
#include "sim/render/terrain_renderer.h"
#include "sim/render/triangle_rasterizer.h"
#include "sim/terrain/flat_terrain.h"
#include "sim/terrain/terrain_factory.h"
#include "test/support/sim_test_scenes.h"

namespace sirvio::sim {
namespace {

using testing::nadir;
using testing::defaultCanyon;

SurfaceBuffer draw(const TerrainViewMesh& mesh, const PinholeCamera& camera) {
  SurfaceBuffer b(camera.width(), camera.height());
  rasterizeTriangles(mesh.vertices(), mesh.triangles(), 0, camera.height(), &b);
  return b;
}

TEST(TerrainViewMesh, FlatGroundFillsTheImageWithCellsOfTheRequestedSize) {
  const FlatTerrain flat(0.0, 20000.0);
  const PinholeCamera camera = CameraOptions{}.camera();
  for (const double cell_px : {2.0, 4.0}) {
    ViewMeshOptions options;
    options.cell_pixels = cell_px;
    const auto mesh = TerrainViewMesh::build(flat, camera, nadir({30, -20, 500}), options, 1);
    const SurfaceBuffer b = draw(mesh, camera);
    for (double iz : b.inv_z) ASSERT_NEAR(iz, 1.0 / 500.0, 1e-12);
    // At least one vertex per cell_px² pixels and not much more: the per-leaf cell count keeps
    // the mesh near the ideal size.
    const double ideal = camera.width() * camera.height() / (cell_px * cell_px);
    EXPECT_GT(mesh.vertices().size(), ideal);
    EXPECT_LT(mesh.vertices().size(), 2.5 * ideal) << "cell " << cell_px;
    // A cell is at most cell_px at its distance; across a plane facing the camera it looks
    // larger off the axis by up to the distance ratio (1.5 in the image corners here).
    double longest = 0.0;
    for (const auto& t : mesh.triangles())
      for (int k = 0; k < 3; ++k) {
        const ScreenVertex &a = mesh.vertices()[t[k]], &c = mesh.vertices()[t[(k + 1) % 3]];
        if (a.nz > 0.99f && c.nz > 0.99f && a.inv_z == c.inv_z)
          longest = std::max(longest, std::hypot(a.u - c.u, a.v - c.v));
      }
    EXPECT_LT(longest, 1.6 * std::sqrt(2.0) * cell_px);
    EXPECT_GT(longest, 0.5 * cell_px);
  }
}

TEST(TerrainViewMesh, VerticesLieOnTheSurfaceTheRayCasterResolves) {
  const auto terrain = defaultCanyon();
  const PinholeCamera camera = CameraOptions{}.camera();
  const double x = 15000.0, y = -3000.0;
  for (const double altitude : {12000.0, 200.0}) {
    const Eigen::Isometry3d T_WC = nadir({x, y, terrain->height(x, y) + altitude});
    const auto mesh = TerrainViewMesh::build(*terrain, camera, T_WC, {}, 1);
    int checked = 0;
    for (size_t k = 0; k < mesh.vertices().size(); k += 97) {
      const ScreenVertex& s = mesh.vertices()[k];
      if (!(s.inv_z > 0.0) || !camera.isInImage(Eigen::Vector2d(s.u, s.v))) continue;
      const Eigen::Vector3d b_C = camera.unproject(Eigen::Vector2d(s.u, s.v));
      const Eigen::Vector3d p_W = T_WC * (b_C / s.inv_z);
      // The mesh sets a vertex's band from the pixel footprint at its coarse position.
      const Eigen::Vector3d p0_C =
          T_WC.inverse() * Eigen::Vector3d(p_W.x(), p_W.y(), terrain->coarseHeight(p_W.x(), p_W.y()));
      const double footprint = p0_C.z() * p0_C.z() / (camera.fx() * p0_C.norm());
      const double h = terrain->surfaceAtScale(p_W.x(), p_W.y(), footprint).height;
      // Skirt vertices hang below the surface; every other vertex is on it.
      if (std::fabs(p_W.z() - h) > 1e-6 * altitude) {
        EXPECT_LT(p_W.z(), h);
        continue;
      }
      ++checked;
    }
    EXPECT_GT(checked, 500);
  }
}

TEST(TerrainViewMesh, LeavesNoCracksWhereLevelsOfDetailMeet) {
  // Oblique across the canyon: leaves of many levels and cell counts meet in view. Every
  // pixel whose ray hits the terrain must be drawn (a crack would show the sky), apart from
  // the rare pixel on an occlusion edge where the mesh and the ray pick different sides.
  const auto terrain = defaultCanyon();
  const PinholeCamera camera = CameraOptions{}.camera();
  Eigen::Isometry3d T_WC = nadir({0.0, -15000.0, 9000.0});
  T_WC.linear() = T_WC.linear() * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const auto mesh = TerrainViewMesh::build(*terrain, camera, T_WC, {}, 2);
  EXPECT_GT(mesh.patches(), 100);
  const SurfaceBuffer b = draw(mesh, camera);
  const TerrainRenderer renderer(terrain, RenderOptions{});
  int hits = 0, missing = 0;
  for (int v = 0; v < camera.height(); v += 2)
    for (int u = 0; u < camera.width(); u += 2) {
      if (!renderer.pixelHit(camera, T_WC, Eigen::Vector2d(u, v))) continue;
      ++hits;
      missing += !(b.inv_z[b.index(u, v)] > 0.0);
    }
  EXPECT_GT(hits, 70000);
  EXPECT_LT(missing, 1e-4 * hits + 1);
}

TEST(TerrainViewMesh, CullsWhatTheCameraCannotSee) {
  const auto terrain = defaultCanyon();
  const PinholeCamera camera = CameraOptions{}.camera();
  // Looking straight up from above the plateau: nothing in view.
  Eigen::Isometry3d up = Eigen::Isometry3d::Identity();
  up.translation() = Eigen::Vector3d(0, 0, terrain->maxHeight() + 100.0);
  const auto none = TerrainViewMesh::build(*terrain, camera, up, {}, 1);
  EXPECT_EQ(none.triangles().size(), 0u);
  // A nadir view needs a few hundred leaves, not the whole 82 km terrain.
  const auto mesh = TerrainViewMesh::build(*terrain, camera, nadir({0, 0, 9000}), {}, 1);
  EXPECT_GT(mesh.patches(), 50);
  EXPECT_LT(mesh.patches(), 2000);
}

TEST(TerrainViewMesh, SameMeshForAnyThreadCount) {
  const auto terrain = defaultCanyon();
  const PinholeCamera camera = CameraOptions{}.camera();
  const Eigen::Isometry3d T = nadir({15000.0, -3000.0, 2000.0});
  const auto one = TerrainViewMesh::build(*terrain, camera, T, {}, 1);
  const auto two = TerrainViewMesh::build(*terrain, camera, T, {}, 2);
  ASSERT_EQ(one.vertices().size(), two.vertices().size());
  ASSERT_EQ(one.triangles(), two.triangles());
  for (size_t k = 0; k < one.vertices().size(); ++k) {
    ASSERT_EQ(one.vertices()[k].u, two.vertices()[k].u);
    ASSERT_EQ(one.vertices()[k].inv_z, two.vertices()[k].inv_z);
  }
}

TEST(TerrainViewMesh, RejectsBadOptions) {
  const FlatTerrain flat(0.0, 1000.0);
  const PinholeCamera camera = CameraOptions{}.camera();
  ViewMeshOptions bad;
  bad.cell_pixels = 0.0;
  EXPECT_THROW(TerrainViewMesh::build(flat, camera, nadir({0, 0, 100}), bad, 1), Error);
  bad = ViewMeshOptions{};
  bad.patch_cells = 0;
  EXPECT_THROW(TerrainViewMesh::build(flat, camera, nadir({0, 0, 100}), bad, 1), Error);
}

}  // namespace
}  // namespace sirvio::sim

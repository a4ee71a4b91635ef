#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/config.h"
#include "core/error.h"
#include "sim/terrain/canyon_terrain.h"
#include "sim/terrain/flat_terrain.h"
#include "sim/terrain/heightfield.h"
#include "sim/terrain/terrain_factory.h"
#include "sim/terrain/tilted_plane_terrain.h"

namespace sirvio::sim {
namespace {

// Random rays from above a terrain, pointing down within 60° of the nadir.
struct RayCase {
  Eigen::Vector3d origin, direction;
};
std::vector<RayCase> downwardRays(int n, double altitude, double spread, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-spread, spread), tilt(-0.6, 0.6);
  std::vector<RayCase> rays;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d o(pos(rng), pos(rng), altitude * (0.5 + 0.5 * std::fabs(tilt(rng))));
    const Eigen::Vector3d d = Eigen::Vector3d(tilt(rng), tilt(rng), -1.0).normalized();
    rays.push_back({o, d});
  }
  return rays;
}

TEST(FlatTerrain, IntersectionIsTheAnalyticDistance) {
  const FlatTerrain flat(-120.0, 50000.0);
  for (const auto& r : downwardRays(200, 5000.0, 5000.0, 1)) {
    const auto hit = flat.intersect(r.origin, r.direction, 1e6);
    ASSERT_TRUE(hit);
    const double expected = (r.origin.z() + 120.0) / -r.direction.z();
    EXPECT_NEAR(hit->distance, expected, 1e-9 * expected);
    EXPECT_NEAR(hit->point.z(), -120.0, 1e-9);
    EXPECT_EQ(hit->normal, Eigen::Vector3d::UnitZ());
  }
  // Up-going rays, too-short rays and rays landing outside the square miss.
  EXPECT_FALSE(flat.intersect(Eigen::Vector3d(0, 0, 100), Eigen::Vector3d::UnitZ(), 1e6));
  EXPECT_FALSE(flat.intersect(Eigen::Vector3d(0, 0, 100), -Eigen::Vector3d::UnitZ(), 200.0));
  EXPECT_FALSE(flat.intersect(Eigen::Vector3d(24990, 0, 100),
                              Eigen::Vector3d(1, 0, -0.01).normalized(), 1e6));
}

TEST(TiltedPlaneTerrain, IntersectionIsTheAnalyticDistance) {
  const Eigen::Vector3d p0(100.0, -200.0, 50.0);
  const double slope = 25.0 * M_PI / 180.0, azimuth = 0.7;
  const TiltedPlaneTerrain plane(p0, slope, azimuth, 60000.0);
  const Eigen::Vector3d n = plane.normal(0, 0);
  EXPECT_NEAR(std::acos(n.z()), slope, 1e-12);
  for (const auto& r : downwardRays(200, 8000.0, 3000.0, 2)) {
    const auto hit = plane.intersect(r.origin, r.direction, 1e6);
    ASSERT_TRUE(hit);
    const double expected = n.dot(p0 - r.origin) / n.dot(r.direction);
    EXPECT_NEAR(hit->distance, expected, 1e-6 * expected);
    EXPECT_NEAR(hit->point.z(), plane.height(hit->point.x(), hit->point.y()), 1e-6);
  }
  // Height rises along the azimuth at tan(slope).
  EXPECT_NEAR(plane.height(p0.x() + std::cos(azimuth), p0.y() + std::sin(azimuth)) - p0.z(),
              std::tan(slope), 1e-12);
}

// A heightfield sampling a plane is that plane exactly (bilinear reproduces planes), so the
// quadtree traversal and the quadratic cell test must give the analytic distance.
TEST(Heightfield, RayCastOnAPlaneGridIsExact) {
  const int n = 513;
  const double spacing = 25.0, x0 = -0.5 * (n - 1) * spacing;
  const double gx = 0.1, gy = -0.15, z0 = 30.0;
  std::vector<float> h(n * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      h[j * n + i] = static_cast<float>(z0 + gx * (x0 + i * spacing) + gy * (x0 + j * spacing));
  const Heightfield field(n, n, x0, x0, spacing, h);
  const Eigen::Vector3d normal = Eigen::Vector3d(-gx, -gy, 1.0).normalized();
  for (const auto& r : downwardRays(500, 3000.0, 1000.0, 3)) {
    const auto hit = field.intersect(r.origin, r.direction, 1e6);
    ASSERT_TRUE(hit);
    // Distance to the plane through the float posts (float rounding of the posts ~1e-4 m).
    const double expected =
        (r.origin.z() - z0 - gx * r.origin.x() - gy * r.origin.y()) /
        -(r.direction.z() - gx * r.direction.x() - gy * r.direction.y());
    EXPECT_NEAR(hit->distance, expected, 1e-6 * expected + 1e-3);
    EXPECT_NEAR((hit->normal - normal).norm(), 0.0, 1e-5);
  }
}

// A 600 m wall across a flat field: a ray aimed at ground behind it meets the wall first.
TEST(Heightfield, WallOccludesWhatLiesBehindIt) {
  const int n = 129;
  const double spacing = 10.0, x0 = -640.0;
  std::vector<float> h(n * n, 0.0f);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      if (i == 70) h[j * n + i] = 600.0f;  // a ridge one post wide at x = 60 m
  const Heightfield field(n, n, x0, x0, spacing, h);
  const Eigen::Vector3d origin(-300.0, 0.0, 300.0);
  const Eigen::Vector3d behind(400.0, 0.0, 0.0);
  const Eigen::Vector3d d = (behind - origin).normalized();
  const auto hit = field.intersect(origin, d, 1e5);
  ASSERT_TRUE(hit);
  EXPECT_GT(hit->point.x(), 50.0);
  EXPECT_LT(hit->point.x(), 60.0 + 1e-9);
  EXPECT_LT(hit->distance, (behind - origin).norm() - 100.0);
  EXPECT_NEAR(hit->point.z(), field.height(hit->point.x(), hit->point.y()), 1e-6);
  // The same ray from the far side of the wall reaches the ground.
  const Eigen::Vector3d o2(200.0, 0.0, 300.0);
  const auto hit2 = field.intersect(o2, (behind - o2).normalized(), 1e5);
  ASSERT_TRUE(hit2);
  EXPECT_NEAR((hit2->point - behind).norm(), 0.0, 1e-6);
}

// A 4 km canyon on a 20 m grid: small enough to ray-cast densely.
TerrainOptions smallCanyon() {
  TerrainOptions o;
  o.size_m = 4000.0;
  o.grid_spacing_m = 20.0;
  o.canyon_floor_half_width_m = 300.0;
  o.canyon_wall_width_m = 400.0;
  return o;
}

// With sub-grid detail, intersect() is the first root of z(s) − h(s) to within centimetres:
// the hit lies on the surface and dense sampling finds the ray above ground before it.
TEST(Heightfield, DetailedIntersectionIsOnTheSurfaceAndFirst) {
  TerrainOptions o = smallCanyon();
  o.plateau_height_m = 500.0;
  o.floor_height_m = -300.0;
  o.crater_density = 20.0;
  const auto field = makeCanyonTerrain(o);
  ASSERT_NE(field->detail(), nullptr);
  int hits = 0;
  for (const auto& r : downwardRays(150, 900.0, 1500.0, 4)) {
    const auto hit = field->intersect(r.origin, r.direction, 1e5);
    if (!hit) continue;
    ++hits;
    const Eigen::Vector3d p = hit->point;
    EXPECT_NEAR(p.z(), field->height(p.x(), p.y()), 0.01);
    for (double s = 0.0; s < hit->distance - 0.05; s += 0.05) {
      const Eigen::Vector3d q = r.origin + s * r.direction;
      ASSERT_GT(q.z(), field->height(q.x(), q.y())) << "an earlier crossing at s = " << s;
    }
  }
  EXPECT_GT(hits, 140);
}

TEST(Heightfield, RendererQueriesStayWithinAFootprintOfTheExactHit) {
  TerrainOptions o = smallCanyon();
  const auto field = makeCanyonTerrain(o);
  const double footprint_per_metre = 1.0 / 320.0;  // a 640 px, 90° camera
  for (const auto& r : downwardRays(100, 600.0, 1200.0, 5)) {
    const auto exact = field->intersect(r.origin, r.direction, 1e5);
    const auto coarse = field->intersectAtScale(r.origin, r.direction, 1e5, footprint_per_metre);
    ASSERT_EQ(static_cast<bool>(exact), static_cast<bool>(coarse));
    if (!exact) continue;
    EXPECT_LT(std::fabs(exact->distance - coarse->distance),
              exact->distance * footprint_per_metre * 2.0);
  }
}

TEST(TerrainFactory, BuildsEachTypeAndRejectsBadInput) {
  TerrainOptions o;
  o.type = "flat";
  o.flat_height_m = 12.0;
  EXPECT_DOUBLE_EQ(makeTerrain(o)->height(3, 4), 12.0);
  o.type = "tilted";
  o.tilt_slope_deg = 10.0;
  EXPECT_NEAR(makeTerrain(o)->normal(0, 0).z(), std::cos(10.0 * M_PI / 180.0), 1e-12);

  o.type = "volcano";
  try {
    makeTerrain(o);
    FAIL() << "no error for an unknown type";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown terrain type 'volcano'"), std::string::npos);
  }
  o.type = "canyon";
  o.floor_height_m = 100.0;
  o.plateau_height_m = 0.0;
  EXPECT_THROW(makeTerrain(o), Error);
  o = TerrainOptions{};
  o.size_m = -5.0;
  EXPECT_THROW(makeTerrain(o), Error);
}

TEST(TerrainOptions, ConfigRejectsUnknownKeysAndBadValues) {
  auto read = [](const std::string& yaml) {
    TerrainOptions o;
    ConfigReader reader(YAML::Load(yaml), "test.yaml", "sim.terrain");
    o.visit(reader);
    reader.rejectUnknownKeys();
    return o;
  };
  EXPECT_EQ(read("type: flat\nflat_height_m: 3").type, "flat");
  EXPECT_THROW(read("type: volcano"), Error);
  EXPECT_THROW(read("size_m: -1"), Error);
  EXPECT_THROW(read("tilt_slope_deg: 95"), Error);
  try {
    read("grid_spacing: 10");
    FAIL() << "no error for an unknown key";
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), "test.yaml");
    EXPECT_NE(std::string(e.what()).find("grid_spacing"), std::string::npos);
  }
  // What printConfig writes reads back.
  TerrainOptions defaults;
  ConfigPrinter printer;
  defaults.visit(printer);
  EXPECT_EQ(read(printer.str()).size_m, defaults.size_m);
}

}  // namespace
}  // namespace sirvio::sim

#include "eval/facet_truth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "sim/terrain/flat_terrain.h"
#include "sim/terrain/tilted_plane_terrain.h"

namespace sirvio {
namespace {

// The camera (T_IC identity) 1000 m above z = 0 looking straight down: R_WI a half turn about
// x, so a camera ray (u, v, 1) points along (u, −v, −1) in W and hits (1000u, −1000v, 0).
GroundTruth hovering() {
  NavState a;
  a.t = 0.0;
  a.p_WI = Eigen::Vector3d(0, 0, 1000);
  a.q_WI = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  NavState b = a;
  b.t = 1.0;
  b.p_WI.x() = 10.0;
  return GroundTruth({a, b}, "test");
}

FrameTracks frame(double t, int track_length) {
  FrameTracks f;
  f.t = t;
  const double uv[3][2] = {{0.1, 0.1}, {-0.1, 0.05}, {0.0, -0.1}};
  for (int i = 0; i < 3; ++i) {
    Observation o;
    o.track_id = 10 + i;
    o.uv = Eigen::Vector2d(uv[i][0], uv[i][1]);
    o.track_length = track_length;
    f.obs.push_back(o);
  }
  return f;
}

TEST(FacetPlanarityTruth, TrackPointsAreTheTerrainHitsOfTheirFirstRay) {
  const GroundTruth truth = hovering();
  FacetPlanarityTruth facets(std::make_shared<sim::FlatTerrain>(0.0, 1e5), truth, SensorOptions{});
  facets.observe(frame(0.0, 1));
  ASSERT_TRUE(facets.point(10));
  EXPECT_LT((*facets.point(10) - Eigen::Vector3d(100, -100, 0)).norm(), 1e-9);
  EXPECT_LT((*facets.point(11) - Eigen::Vector3d(-100, -50, 0)).norm(), 1e-9);
  EXPECT_LT((*facets.point(12) - Eigen::Vector3d(0, 100, 0)).norm(), 1e-9);
  // Later observations do not move a recorded point.
  facets.observe(frame(1.0, 2));
  EXPECT_LT((*facets.point(10) - Eigen::Vector3d(100, -100, 0)).norm(), 1e-9);
}

TEST(FacetPlanarityTruth, ZeroOnAPlaneAndEmptyWithoutItsTracks) {
  const GroundTruth truth = hovering();
  const auto tilted = std::make_shared<sim::TiltedPlaneTerrain>(Eigen::Vector3d::Zero(), 0.3, 0.7, 1e5);
  FacetPlanarityTruth facets(tilted, truth, SensorOptions{});
  facets.observe(frame(0.0, 1));
  const auto e = facets.planarityError(0.5, {10, 11, 12});
  ASSERT_TRUE(e);
  EXPECT_NEAR(*e, 0.0, 1e-6);
  EXPECT_FALSE(facets.planarityError(0.5, {10, 11, 99}));  // a track never seen
  EXPECT_FALSE(facets.planarityError(2.0, {10, 11, 12}));  // outside the truth

  FacetPlanarityTruth late(tilted, truth, SensorOptions{});
  late.observe(frame(0.0, 5));  // first seen mid-track: its first ray is unknown
  EXPECT_FALSE(late.point(10));
}

}  // namespace
}  // namespace sirvio

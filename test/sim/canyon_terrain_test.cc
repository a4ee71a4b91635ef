#include <gtest/gtest.h>

#include <cmath>

#include "sim/canyon_terrain.h"

namespace sirvio::sim {
namespace {

// The default canyon (81.92 km square, 40 m posts), built once for all tests here.
const Heightfield& defaultCanyon() {
  static const auto terrain = makeCanyonTerrain(TerrainOptions{});
  return *terrain;
}

TEST(CanyonTerrain, CoversEightyKilometresWithEightKilometresOfRelief) {
  const Heightfield& t = defaultCanyon();
  const Eigen::AlignedBox2d b = t.bounds();
  EXPECT_GE(b.sizes().x(), 80000.0);
  EXPECT_GE(b.sizes().y(), 80000.0);
  double lo = 1e9, hi = -1e9;
  for (int j = 0; j < t.ny(); ++j)
    for (int i = 0; i < t.nx(); ++i) {
      lo = std::min(lo, static_cast<double>(t.post(i, j)));
      hi = std::max(hi, static_cast<double>(t.post(i, j)));
    }
  EXPECT_GE(hi - lo, 8000.0);
  EXPECT_LE(t.minHeight(), lo);
  EXPECT_GE(t.maxHeight(), hi);
}

TEST(CanyonTerrain, HasSteepWallsAndLevelPlateaus) {
  const Heightfield& t = defaultCanyon();
  const double tan30 = std::tan(30.0 * M_PI / 180.0);
  long steep = 0, level = 0, total = 0;
  for (int j = 1; j + 1 < t.ny(); j += 2)
    for (int i = 1; i + 1 < t.nx(); i += 2) {
      const double gx = (t.post(i + 1, j) - t.post(i - 1, j)) / (2.0 * t.spacing());
      const double gy = (t.post(i, j + 1) - t.post(i, j - 1)) / (2.0 * t.spacing());
      const double g = std::hypot(gx, gy);
      steep += g >= tan30;
      level += g < 0.1;
      ++total;
    }
  // Walls: a few per cent of the area at 30° and more; most of it plateau or floor.
  EXPECT_GT(static_cast<double>(steep) / total, 0.02);
  EXPECT_GT(static_cast<double>(level) / total, 0.3);
}

TEST(CanyonTerrain, DetailContinuesBelowOneMetre) {
  const Heightfield& t = defaultCanyon();
  ASSERT_NE(t.detail(), nullptr);
  EXPECT_LE(t.detail()->finestWavelength(), 0.5);
  // Relief between points 0.25 m apart, with the grid's bilinear part removed: the sub-grid
  // detail alone, which must be centimetres, not zero.
  double rms = 0.0;
  int n = 0;
  for (double x = 1000.3; x < 1400.0; x += 1.7, ++n) {
    const double y = -2000.0 + 0.37 * x;
    const double d = (t.height(x + 0.25, y) - t.gridHeight(x + 0.25, y)) -
                     (t.height(x, y) - t.gridHeight(x, y));
    rms += d * d;
  }
  rms = std::sqrt(rms / n);
  EXPECT_GT(rms, 0.005);
  EXPECT_LT(rms, 0.5);
}

TEST(CanyonTerrain, SameSeedSameTerrainOtherSeedOther) {
  TerrainOptions o;
  o.size_m = 8000.0;
  o.canyon_floor_half_width_m = 800.0;
  o.canyon_wall_width_m = 1200.0;
  int n1 = 0, n2 = 0, n3 = 0;
  const auto a = canyonHeights(o, &n1);
  const auto b = canyonHeights(o, &n2);
  o.seed = 2;
  const auto c = canyonHeights(o, &n3);
  EXPECT_EQ(a, b);
  ASSERT_EQ(a.size(), c.size());
  EXPECT_NE(a, c);
}

TEST(CanyonTerrain, NormalIsTheGradientOfHeight) {
  const Heightfield& t = defaultCanyon();
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(1234.5, -876.25), Eigen::Vector2d(-20000.1, 15000.7),
                                  Eigen::Vector2d(5.5, 3000.25)}) {
    const double e = 1e-4;
    const double gx = (t.height(p.x() + e, p.y()) - t.height(p.x() - e, p.y())) / (2 * e);
    const double gy = (t.height(p.x(), p.y() + e) - t.height(p.x(), p.y() - e)) / (2 * e);
    const Eigen::Vector3d expected = Eigen::Vector3d(-gx, -gy, 1.0).normalized();
    EXPECT_LT((t.normal(p.x(), p.y()) - expected).norm(), 1e-4);
  }
}

}  // namespace
}  // namespace sirvio::sim

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "sim/terrain/canyon_terrain.h"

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

TEST(CanyonTerrain, BatchDetailEqualsThePointwiseDetail) {
  // The mesh evaluates its vertices in batches (vector lanes, padding on the last); every
  // point must get what the ray caster's scalar evaluate() gives it, whatever its band and
  // its neighbours in the batch.
  const HeightDetail& detail = *defaultCanyon().detail();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-40000.0, 40000.0), band(-3.0, 8.0);
  for (const int n : {1, 7, 8, 9, 100}) {
    std::vector<double> x(n), y(n), m(n), h(n), gx(n), gy(n);
    for (int i = 0; i < n; ++i) {
      x[i] = pos(rng);
      y[i] = pos(rng);
      m[i] = std::exp2(band(rng));  // 0.125 m to 256 m: none to all octaves
    }
    detail.evaluateBatch(x.data(), y.data(), m.data(), h.data(), gx.data(), gy.data(), n);
    for (int i = 0; i < n; ++i) {
      Eigen::Vector2d g;
      const double expected = detail.evaluate(x[i], y[i], m[i], &g);
      EXPECT_NEAR(h[i], expected, 1e-12 * (1.0 + std::fabs(expected)));
      EXPECT_NEAR(gx[i], g.x(), 1e-12);
      EXPECT_NEAR(gy[i], g.y(), 1e-12);
    }
  }
  // The surface a mesh vertex samples agrees with the point query too.
  const std::vector<double> x = {100.0, -5000.5, 20000.25}, y = {-7.0, 3000.0, -15000.0};
  const std::vector<double> fp = {0.3, 2.0, 40.0};
  std::vector<SurfaceSample> batch(3);
  defaultCanyon().surfacesAtScale(x.data(), y.data(), fp.data(), batch.data(), 3);
  for (int i = 0; i < 3; ++i) {
    const SurfaceSample one = defaultCanyon().surfaceAtScale(x[i], y[i], fp[i]);
    EXPECT_NEAR(batch[i].height, one.height, 1e-9);
    EXPECT_LT((batch[i].normal - one.normal).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace sirvio::sim

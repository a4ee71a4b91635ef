#include "sim/render/triangle_rasterizer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace sirvio::sim {
namespace {

ScreenVertex vertex(double u, double v, double inv_z = 1.0, float nz = 1.f) {
  ScreenVertex s;
  s.u = u;
  s.v = v;
  s.inv_z = inv_z;
  s.nz = nz;
  return s;
}

int covered(const SurfaceBuffer& b) {
  int n = 0;
  for (double iz : b.inv_z) n += iz > 0.0;
  return n;
}

// Pixels drawn by one triangle alone.
std::vector<bool> coverage(const std::vector<ScreenVertex>& v, std::array<uint32_t, 3> t, int w,
                           int h) {
  SurfaceBuffer b(w, h);
  rasterizeTriangles(v, {t}, 0, h, &b);
  std::vector<bool> c(b.inv_z.size());
  for (size_t k = 0; k < c.size(); ++k) c[k] = b.inv_z[k] > 0.0;
  return c;
}

TEST(TriangleRasterizer, TwoTrianglesOfASquareCoverEveryPixelCentreInsideIt) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  for (int trial = 0; trial < 50; ++trial) {
    // On the first trial the corners sit on pixel centres, so the diagonal runs through them.
    const double x0 = 10 + (trial ? jitter(rng) : 0), y0 = 8 + (trial ? jitter(rng) : 0);
    const double x1 = 31 + (trial ? jitter(rng) : 0), y1 = 27 + (trial ? jitter(rng) : 0);
    const std::vector<ScreenVertex> v = {vertex(x0, y0), vertex(x1, y0), vertex(x1, y1),
                                         vertex(x0, y1)};
    const auto a = coverage(v, {0, 1, 2}, 48, 40), b = coverage(v, {0, 2, 3}, 48, 40);
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 48; ++x) {
        const bool inside = x > x0 && x < x1 && y > y0 && y < y1;
        const size_t k = static_cast<size_t>(y) * 48 + x;
        if (inside) {
          EXPECT_TRUE(a[k] || b[k]) << "gap at " << x << "," << y;
        }
        const bool outside = x < x0 - 1e-6 || x > x1 + 1e-6 || y < y0 - 1e-6 || y > y1 + 1e-6;
        if (outside) {
          EXPECT_FALSE(a[k] || b[k]) << "spill at " << x << "," << y;
        }
      }
  }
}

TEST(TriangleRasterizer, DepthOfAPlaneIsExactAndTheNearerSurfaceWins) {
  // A pinhole (f = 100, centre (50, 50)) looks at the plane z = 10 + 0.3 x: 1/z is affine in
  // the image, so interpolating it between projected vertices is exact.
  auto project = [](double x, double y, float nz) {
    const double z = 10.0 + 0.3 * x;
    return vertex(50 + 100 * x / z, 50 + 100 * y / z, 1.0 / z, nz);
  };
  std::vector<ScreenVertex> v = {project(-3, -3, 1.f), project(3, -3, 1.f), project(0, 4, 1.f)};
  // A second, nearer triangle (z = 5) over part of the first, drawn before and after it.
  v.push_back(vertex(40, 40, 0.2, -1.f));
  v.push_back(vertex(60, 40, 0.2, -1.f));
  v.push_back(vertex(50, 55, 0.2, -1.f));
  for (const bool near_first : {false, true}) {
    SurfaceBuffer b(100, 100);
    std::vector<std::array<uint32_t, 3>> tris = {{0, 1, 2}, {3, 4, 5}};
    if (near_first) std::swap(tris[0], tris[1]);
    rasterizeTriangles(v, tris, 0, 100, &b);
    int checked = 0;
    for (int y = 0; y < 100; ++y)
      for (int x = 0; x < 100; ++x) {
        const size_t k = b.index(x, y);
        if (!(b.inv_z[k] > 0.0)) continue;
        if (b.nz[k] < 0.f) {
          EXPECT_NEAR(b.inv_z[k], 0.2, 1e-12);
          continue;
        }
        // The ray through (x, y) meets the plane where z = 10 + 0.3·(x − 50)·z / 100.
        const double z = 10.0 / (1.0 - 0.3 * (x - 50) / 100.0);
        EXPECT_NEAR(b.inv_z[k], 1.0 / z, 1e-12);
        ++checked;
      }
    EXPECT_GT(checked, 500);
    EXPECT_NEAR(b.inv_z[b.index(50, 45)], 0.2, 1e-12);  // the nearer triangle, whatever the order
  }
}

TEST(TriangleRasterizer, RowBandsGiveTheSameBufferAsOnePass) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(-5, 85), depth(0.01, 1.0);
  std::vector<ScreenVertex> v;
  std::vector<std::array<uint32_t, 3>> tris;
  for (uint32_t t = 0; t < 300; ++t) {
    for (int k = 0; k < 3; ++k) v.push_back(vertex(pos(rng), pos(rng), depth(rng), 0.5f + t));
    tris.push_back({3 * t, 3 * t + 1, 3 * t + 2});
  }
  SurfaceBuffer whole(80, 80), bands(80, 80);
  rasterizeTriangles(v, tris, 0, 80, &whole);
  for (int r = 0; r < 80; r += 13) rasterizeTriangles(v, tris, r, r + 13, &bands);
  EXPECT_GT(covered(whole), 3000);
  EXPECT_EQ(whole.inv_z, bands.inv_z);
  for (size_t k = 0; k < whole.inv_z.size(); ++k)
    if (whole.inv_z[k] > 0.0) {
      EXPECT_EQ(whole.nz[k], bands.nz[k]);
    }
}

// The inside test at every pixel centre of the bounding box, with the weights stepped along
// the row as rasterizeTriangles steps them: what the rasterizer's early end of a row must
// reproduce bit for bit.
SurfaceBuffer drawnByTestingTheWholeBox(const std::vector<ScreenVertex>& v,
                                        const std::vector<std::array<uint32_t, 3>>& tris, int w,
                                        int h) {
  SurfaceBuffer b(w, h);
  auto edge = [](const ScreenVertex& a, const ScreenVertex& c, double u, double y) {
    return (c.u - a.u) * (y - a.v) - (c.v - a.v) * (u - a.u);
  };
  for (const auto& t : tris) {
    const ScreenVertex &A = v[t[0]], &B = v[t[1]], &C = v[t[2]];
    const double area = edge(A, B, C.u, C.v);
    if (!(std::fabs(area) > 1e-12)) continue;
    const double inv_area = 1.0 / area;
    auto weight = [&](const ScreenVertex& p, const ScreenVertex& q, double* du, double* dv,
                      double* w0) {
      *du = -(q.v - p.v) * inv_area;
      *dv = (q.u - p.u) * inv_area;
      *w0 = ((q.v - p.v) * p.u - (q.u - p.u) * p.v) * inv_area;
    };
    double au, av, a0, bu, bv, b0, cu, cv, c0;
    weight(B, C, &au, &av, &a0);
    weight(C, A, &bu, &bv, &b0);
    weight(A, B, &cu, &cv, &c0);
    const int u0 = std::max(0, static_cast<int>(std::ceil(std::min({A.u, B.u, C.u}))));
    const int u1 = std::min(w - 1, static_cast<int>(std::floor(std::max({A.u, B.u, C.u}))));
    const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({A.v, B.v, C.v}))));
    const int y1 = std::min(h - 1, static_cast<int>(std::floor(std::max({A.v, B.v, C.v}))));
    for (int y = y0; y <= y1; ++y) {
      double wa = au * u0 + av * y + a0, wb = bu * u0 + bv * y + b0, wc = cu * u0 + cv * y + c0;
      for (int u = u0; u <= u1; ++u, wa += au, wb += bu, wc += cu) {
        if (!(wa >= -1e-9 && wb >= -1e-9 && wc >= -1e-9)) continue;
        const double iz = wa * A.inv_z + wb * B.inv_z + wc * C.inv_z;
        const size_t k = b.index(u, y);
        if (!(iz > b.inv_z[k])) continue;
        b.inv_z[k] = iz;
        b.nz[k] = static_cast<float>(wa * A.nz + wb * B.nz + wc * C.nz);
      }
    }
  }
  return b;
}

TEST(TriangleRasterizer, EndingARowAfterItsInsideRunDrawsWhatTestingTheWholeBoxDraws) {
  // Slivers (the rows a row's early end skips are long there), small mesh-sized triangles,
  // and triangles whose vertices sit on pixel centres, so edges run through them.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> pos(-5, 85), small(-2.5, 2.5), depth(0.01, 1.0);
  std::vector<ScreenVertex> v;
  std::vector<std::array<uint32_t, 3>> tris;
  auto add = [&](ScreenVertex a, ScreenVertex b, ScreenVertex c) {
    const uint32_t n = static_cast<uint32_t>(v.size());
    v.insert(v.end(), {a, b, c});
    tris.push_back({n, n + 1, n + 2});
  };
  for (int t = 0; t < 400; ++t) {
    const double x = pos(rng), y = pos(rng), dx = pos(rng) - x, dy = pos(rng) - y;
    const double wide = 0.02 + 0.5 * depth(rng);
    add(vertex(x, y, depth(rng), 0.1f), vertex(x + dx, y + dy, depth(rng), 0.2f),
        vertex(x + dx + wide * dy / 40, y + dy - wide * dx / 40, depth(rng), 0.3f));
  }
  for (int t = 0; t < 2000; ++t) {
    const double x = pos(rng), y = pos(rng);
    add(vertex(x, y, depth(rng), 0.4f), vertex(x + small(rng), y + small(rng), depth(rng), 0.5f),
        vertex(x + small(rng), y + small(rng), depth(rng), 0.6f));
  }
  for (int t = 0; t < 200; ++t) {
    const double x = std::round(pos(rng)), y = std::round(pos(rng));
    add(vertex(x, y, depth(rng), 0.7f), vertex(x + std::round(pos(rng) / 8), y, depth(rng), 0.8f),
        vertex(x, y + std::round(pos(rng) / 8), depth(rng), 0.9f));
  }
  SurfaceBuffer drawn(80, 80);
  rasterizeTriangles(v, tris, 0, 80, &drawn);
  const SurfaceBuffer expected = drawnByTestingTheWholeBox(v, tris, 80, 80);
  EXPECT_GT(covered(drawn), 4000);
  EXPECT_EQ(drawn.inv_z, expected.inv_z);
  for (size_t k = 0; k < drawn.inv_z.size(); ++k)
    if (drawn.inv_z[k] > 0.0) {
      EXPECT_EQ(drawn.nz[k], expected.nz[k]) << k;
    }
}

TEST(TriangleRasterizer, DegenerateAndOffImageTrianglesDrawNothing) {
  const std::vector<ScreenVertex> v = {vertex(5, 5),     vertex(10, 10),   vertex(15, 15),
                                       vertex(-50, -50), vertex(-40, -50), vertex(-45, -40)};
  SurfaceBuffer b(20, 20);
  rasterizeTriangles(v, {{0, 1, 2}, {3, 4, 5}}, 0, 20, &b);
  EXPECT_EQ(covered(b), 0);
}

}  // namespace
}  // namespace sirvio::sim

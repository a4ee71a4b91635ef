#include "sim/render/triangle_rasterizer.h"

#include <algorithm>
#include <cmath>

namespace sirvio::sim {
namespace {

// A pixel centre on an edge shared by two triangles must land in one of them: the two edge
// functions are computed from the same vertices in opposite order, which may round both
// slightly negative, so a barycentric weight down to −kEdgeSlack still counts as inside (the
// z-test settles the double hit).
constexpr double kEdgeSlack = 1e-9;

// Integer ceil and floor of a pixel coordinate without a libm call (the baseline x86-64 ISA
// has no rounding instruction); coordinates are clamped far outside any image first.
inline int ceilToInt(double x) {
  x = std::clamp(x, -1e6, 1e6);
  const int i = static_cast<int>(x);
  return i < x ? i + 1 : i;
}
inline int floorToInt(double x) {
  x = std::clamp(x, -1e6, 1e6);
  const int i = static_cast<int>(x);
  return i > x ? i - 1 : i;
}

// Twice the signed area of (a, b, p).
inline double edge(const ScreenVertex& a, const ScreenVertex& b, double u, double v) {
  return (b.u - a.u) * (v - a.v) - (b.v - a.v) * (u - a.u);
}

}  // namespace

void SurfaceBuffer::reset(int w, int h) {
  width = w;
  height = h;
  const size_t n = static_cast<size_t>(w) * h;
  inv_z.assign(n, 0.0);
  // Normals are read only where inv_z > 0, that is after a triangle wrote them.
  nx.resize(n);
  ny.resize(n);
  nz.resize(n);
}

void rasterizeTriangles(const std::vector<ScreenVertex>& vertices,
                        const std::vector<std::array<uint32_t, 3>>& triangles, int row_begin,
                        int row_end, SurfaceBuffer* buffer) {
  const int W = buffer->width;
  row_begin = std::max(row_begin, 0);
  row_end = std::min(row_end, buffer->height);
  for (const auto& t : triangles) {
    const ScreenVertex& a = vertices[t[0]];
    const ScreenVertex& b = vertices[t[1]];
    const ScreenVertex& c = vertices[t[2]];
    const double v_min = std::min({a.v, b.v, c.v}), v_max = std::max({a.v, b.v, c.v});
    const int v0 = std::max(row_begin, ceilToInt(v_min));
    const int v1 = std::min(row_end - 1, floorToInt(v_max));
    if (v0 > v1) continue;
    const double u_min = std::min({a.u, b.u, c.u}), u_max = std::max({a.u, b.u, c.u});
    const int u0 = std::max(0, ceilToInt(u_min));
    const int u1 = std::min(W - 1, floorToInt(u_max));
    if (u0 > u1) continue;
    const double area = edge(a, b, c.u, c.v);
    if (!(std::fabs(area) > 1e-12)) continue;
    const double inv_area = 1.0 / area;
    // Barycentric weights as affine functions of (u, v): w = du·u + dv·v + w0.
    const auto weight = [&](const ScreenVertex& p, const ScreenVertex& q, double* du,
                            double* dv, double* w0) {
      *du = -(q.v - p.v) * inv_area;
      *dv = (q.u - p.u) * inv_area;
      *w0 = ((q.v - p.v) * p.u - (q.u - p.u) * p.v) * inv_area;
    };
    double au, av, a0, bu, bv, b0, cu, cv, c0;
    weight(b, c, &au, &av, &a0);
    weight(c, a, &bu, &bv, &b0);
    weight(a, b, &cu, &cv, &c0);
    for (int v = v0; v <= v1; ++v) {
      double* iz_row = &buffer->inv_z[buffer->index(0, v)];
      // Weights step by (au, bu, cu) along the row.
      double wa = au * u0 + av * v + a0, wb = bu * u0 + bv * v + b0, wc = cu * u0 + cv * v + c0;
      // Each weight is monotone along the row (rounding is monotone, so w + au never
      // crosses w in the other direction), so the inside pixels are one run: the first
      // outside pixel after it ends the row, with the same bits as testing the rest.
      bool entered = false;
      for (int u = u0; u <= u1; ++u, wa += au, wb += bu, wc += cu) {
        const bool inside = (wa >= -kEdgeSlack) & (wb >= -kEdgeSlack) & (wc >= -kEdgeSlack);
        if (!inside) {
          if (entered) break;
          continue;
        }
        entered = true;
        const double iz = wa * a.inv_z + wb * b.inv_z + wc * c.inv_z;
        if (!(iz > iz_row[u])) continue;
        iz_row[u] = iz;
        const size_t k = buffer->index(u, v);
        buffer->nx[k] = static_cast<float>(wa * a.nx + wb * b.nx + wc * c.nx);
        buffer->ny[k] = static_cast<float>(wa * a.ny + wb * b.ny + wc * c.ny);
        buffer->nz[k] = static_cast<float>(wa * a.nz + wb * b.nz + wc * c.nz);
      }
    }
  }
}

}  // namespace sirvio::sim

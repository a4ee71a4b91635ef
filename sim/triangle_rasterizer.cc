#include "sim/triangle_rasterizer.h"

#include <algorithm>
#include <cmath>

namespace sirvio::sim {
namespace {

// A pixel centre on an edge shared by two triangles must land in one of them: the two edge
// functions are computed from the same vertices in opposite order, which may round both
// slightly negative, so a barycentric weight down to −kEdgeSlack still counts as inside (the
// z-test settles the double hit).
constexpr double kEdgeSlack = 1e-9;

inline double edge(const ScreenVertex& a, const ScreenVertex& b, double u, double v) {
  return (b.u - a.u) * (v - a.v) - (b.v - a.v) * (u - a.u);
}

}  // namespace

SurfaceBuffer::SurfaceBuffer(int w, int h)
    : width(w),
      height(h),
      inv_z(static_cast<size_t>(w) * h, 0.0),
      nx(inv_z.size(), 0.f),
      ny(inv_z.size(), 0.f),
      nz(inv_z.size(), 0.f) {}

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
    const int v0 = std::max(row_begin, static_cast<int>(std::ceil(v_min)));
    const int v1 = std::min(row_end - 1, static_cast<int>(std::floor(v_max)));
    if (v0 > v1) continue;
    const double u_min = std::min({a.u, b.u, c.u}), u_max = std::max({a.u, b.u, c.u});
    const int u0 = std::max(0, static_cast<int>(std::ceil(u_min)));
    const int u1 = std::min(W - 1, static_cast<int>(std::floor(u_max)));
    if (u0 > u1) continue;
    const double area = edge(a, b, c.u, c.v);
    if (!(std::fabs(area) > 1e-12)) continue;
    const double inv_area = 1.0 / area;
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        const double wa = edge(b, c, u, v) * inv_area;
        const double wb = edge(c, a, u, v) * inv_area;
        const double wc = edge(a, b, u, v) * inv_area;
        if (wa < -kEdgeSlack || wb < -kEdgeSlack || wc < -kEdgeSlack) continue;
        const double iz = wa * a.inv_z + wb * b.inv_z + wc * c.inv_z;
        const size_t k = buffer->index(u, v);
        if (!(iz > buffer->inv_z[k])) continue;
        buffer->inv_z[k] = iz;
        buffer->nx[k] = static_cast<float>(wa * a.nx + wb * b.nx + wc * c.nx);
        buffer->ny[k] = static_cast<float>(wa * a.ny + wb * b.ny + wc * c.ny);
        buffer->nz[k] = static_cast<float>(wa * a.nz + wb * b.nz + wc * c.nz);
      }
  }
}

}  // namespace sirvio::sim

#include "sim/terrain/heightfield.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace sirvio::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Smallest t in [0, t_max] with A t² + B t + C <= 0, given C > 0; false when there is none.
bool firstNonPositive(double A, double B, double C, double t_max, double* t) {
  const double scale = std::fabs(B) + std::fabs(A) * t_max;
  if (std::fabs(A) * t_max <= 1e-14 * scale || A == 0.0) {
    if (B >= 0.0) return false;
    *t = -C / B;
    return *t <= t_max;
  }
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0.0) return false;
  // Numerically stable roots (Numerical Recipes 5.6).
  const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
  double r1 = q / A, r2 = q != 0.0 ? C / q : kInf;
  if (r1 > r2) std::swap(r1, r2);
  const double first = r1 >= 0.0 ? r1 : r2;
  if (!(first >= 0.0) || first > t_max) return false;
  *t = first;
  return true;
}

// Ray parameters where the ray is inside [lo, hi] along one axis.
inline void slab(double o, double inv_d, double d, double lo, double hi, double* t0, double* t1) {
  if (d == 0.0) {
    if (o < lo || o > hi) {
      *t0 = kInf;
      *t1 = -kInf;
    } else {
      *t0 = -kInf;
      *t1 = kInf;
    }
    return;
  }
  double a = (lo - o) * inv_d, b = (hi - o) * inv_d;
  if (a > b) std::swap(a, b);
  *t0 = a;
  *t1 = b;
}

}  // namespace

struct Heightfield::Ray {
  Eigen::Vector3d o, d, inv_d;
  double footprint_per_metre;  // 0: full detail
  double tolerance;   // convergence per metre of distance (0: 1e-6 m)
  double horizontal;  // |d_xy|
  double amplitude;   // bound of the detail any part of the ray sees
};

Heightfield::Heightfield(int nx, int ny, double x0, double y0, double spacing,
                         std::vector<float> heights, std::shared_ptr<const HeightDetail> detail)
    : nx_(nx), ny_(ny), x0_(x0), y0_(y0), spacing_(spacing), heights_(std::move(heights)),
      detail_(std::move(detail)) {
  if (nx < 2 || ny < 2) throw Error("heightfield needs at least 2x2 posts");
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    throw Error("heightfield post spacing must be positive");
  if (heights_.size() != static_cast<size_t>(nx) * ny)
    throw Error("heightfield: " + std::to_string(heights_.size()) + " heights for " +
                std::to_string(nx) + "x" + std::to_string(ny) + " posts");
  for (float h : heights_)
    if (!std::isfinite(h)) throw Error("heightfield: a post height is not finite");
  buildPyramid();
}

void Heightfield::buildPyramid() {
  Level base;
  base.w = nx_ - 1;
  base.h = ny_ - 1;
  base.lo.resize(static_cast<size_t>(base.w) * base.h);
  base.hi.resize(base.lo.size());
  for (int j = 0; j < base.h; ++j)
    for (int i = 0; i < base.w; ++i) {
      // A bilinear patch is a convex combination of its corners: they bound it.
      const float a = post(i, j), b = post(i + 1, j), c = post(i, j + 1), d = post(i + 1, j + 1);
      base.lo[static_cast<size_t>(j) * base.w + i] = std::min(std::min(a, b), std::min(c, d));
      base.hi[static_cast<size_t>(j) * base.w + i] = std::max(std::max(a, b), std::max(c, d));
    }
  levels_.push_back(std::move(base));
  while (levels_.back().w > 1 || levels_.back().h > 1) {
    const Level& f = levels_.back();
    Level c;
    c.w = (f.w + 1) / 2;
    c.h = (f.h + 1) / 2;
    c.lo.assign(static_cast<size_t>(c.w) * c.h, std::numeric_limits<float>::max());
    c.hi.assign(c.lo.size(), std::numeric_limits<float>::lowest());
    for (int j = 0; j < f.h; ++j)
      for (int i = 0; i < f.w; ++i) {
        const size_t k = static_cast<size_t>(j / 2) * c.w + i / 2;
        c.lo[k] = std::min(c.lo[k], f.lo[static_cast<size_t>(j) * f.w + i]);
        c.hi[k] = std::max(c.hi[k], f.hi[static_cast<size_t>(j) * f.w + i]);
      }
    levels_.push_back(std::move(c));
  }
  const double amp = detail_ ? detail_->amplitudeBound(detail_->finestWavelength()) : 0.0;
  min_height_ = levels_.back().lo[0] - amp;
  max_height_ = levels_.back().hi[0] + amp;
}

Eigen::AlignedBox2d Heightfield::bounds() const {
  return Eigen::AlignedBox2d(Eigen::Vector2d(x0_, y0_),
                             Eigen::Vector2d(x0_ + (nx_ - 1) * spacing_, y0_ + (ny_ - 1) * spacing_));
}

double Heightfield::gridHeight(double x, double y, Eigen::Vector2d* gradient) const {
  const double gx = std::clamp((x - x0_) / spacing_, 0.0, nx_ - 1.0);
  const double gy = std::clamp((y - y0_) / spacing_, 0.0, ny_ - 1.0);
  const int i = std::min(static_cast<int>(gx), nx_ - 2);
  const int j = std::min(static_cast<int>(gy), ny_ - 2);
  const double u = gx - i, v = gy - j;
  const double a = post(i, j), b = post(i + 1, j), c = post(i, j + 1), d = post(i + 1, j + 1);
  const double k1 = b - a, k2 = c - a, k3 = a - b - c + d;
  if (gradient) {
    // Outside the grid the height is clamped, so it is flat there.
    const bool inside_x = x >= x0_ && x <= x0_ + (nx_ - 1) * spacing_;
    const bool inside_y = y >= y0_ && y <= y0_ + (ny_ - 1) * spacing_;
    *gradient = Eigen::Vector2d(inside_x ? (k1 + k3 * v) / spacing_ : 0.0,
                                inside_y ? (k2 + k3 * u) / spacing_ : 0.0);
  }
  return a + k1 * u + k2 * v + k3 * u * v;
}

double Heightfield::evalHeight(double x, double y, double min_wavelength,
                               Eigen::Vector2d* grad) const {
  double h = gridHeight(x, y, grad);
  if (detail_) {
    Eigen::Vector2d g;
    h += detail_->evaluate(x, y, min_wavelength, grad ? &g : nullptr);
    if (grad) *grad += g;
  }
  return h;
}

double Heightfield::height(double x, double y) const {
  return evalHeight(x, y, detail_ ? detail_->finestWavelength() : 0.0, nullptr);
}

Eigen::Vector3d Heightfield::normal(double x, double y) const {
  Eigen::Vector2d g;
  evalHeight(x, y, detail_ ? detail_->finestWavelength() : 0.0, &g);
  return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
}

Eigen::Vector2d Heightfield::smoothGridGradient(double x, double y) const {
  // Bilinear interpolation of central-difference post gradients: the shading normal is
  // continuous across cell edges, so the grid does not show as facets up close.
  const double gx = std::clamp((x - x0_) / spacing_, 0.0, nx_ - 1.0);
  const double gy = std::clamp((y - y0_) / spacing_, 0.0, ny_ - 1.0);
  const int i = std::min(static_cast<int>(gx), nx_ - 2);
  const int j = std::min(static_cast<int>(gy), ny_ - 2);
  const double u = gx - i, v = gy - j;
  auto postGradient = [&](int pi, int pj) {
    const int il = std::max(pi - 1, 0), ir = std::min(pi + 1, nx_ - 1);
    const int jl = std::max(pj - 1, 0), jr = std::min(pj + 1, ny_ - 1);
    return Eigen::Vector2d((post(ir, pj) - post(il, pj)) / ((ir - il) * spacing_),
                           (post(pi, jr) - post(pi, jl)) / ((jr - jl) * spacing_));
  };
  return (1 - u) * (1 - v) * postGradient(i, j) + u * (1 - v) * postGradient(i + 1, j) +
         (1 - u) * v * postGradient(i, j + 1) + u * v * postGradient(i + 1, j + 1);
}

Eigen::Vector3d Heightfield::normalAtScale(double x, double y, double footprint) const {
  Eigen::Vector2d g = smoothGridGradient(x, y);
  if (detail_) {
    Eigen::Vector2d gd;
    detail_->evaluate(x, y, std::max(detail_->finestWavelength(), 2.0 * footprint), &gd);
    g += gd;
  }
  return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
}

double Heightfield::geometryWavelength(double footprint) const {
  // Relief of wavelength below eight footprints has an amplitude below a third of a
  // footprint (amplitude/wavelength is 0.04 for the canyon), so leaving it out of the
  // geometry moves a pixel's hit by a fraction of the pixel; shading keeps it (normalAtScale).
  return std::max(detail_->finestWavelength(), 8.0 * footprint);
}

SurfaceSample Heightfield::surfaceAtScale(double x, double y, double footprint) const {
  // A mesh vertex holds the geometry band of intersectAtScale() in its height and normal:
  // vertices are a few pixels apart, so finer shading relief would alias between them.
  SurfaceSample sample;
  sample.height = gridHeight(x, y);
  Eigen::Vector2d g = smoothGridGradient(x, y);
  if (detail_) {
    Eigen::Vector2d gd;
    sample.height += detail_->evaluate(x, y, geometryWavelength(footprint), &gd);
    g += gd;
  }
  sample.normal = Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
  return sample;
}

void Heightfield::surfacesAtScale(const double* x, const double* y, const double* footprint,
                                  SurfaceSample* out, int n) const {
  if (!detail_) {
    for (int i = 0; i < n; ++i) out[i] = surfaceAtScale(x[i], y[i], footprint[i]);
    return;
  }
  thread_local std::vector<double> band, h, gx, gy;
  band.resize(n);
  h.resize(n);
  gx.resize(n);
  gy.resize(n);
  for (int i = 0; i < n; ++i) band[i] = geometryWavelength(footprint[i]);
  detail_->evaluateBatch(x, y, band.data(), h.data(), gx.data(), gy.data(), n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d g = smoothGridGradient(x[i], y[i]) + Eigen::Vector2d(gx[i], gy[i]);
    out[i].height = gridHeight(x[i], y[i]) + h[i];
    out[i].normal = Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
  }
}

void Heightfield::heightRange(const Eigen::AlignedBox2d& box, double* lo, double* hi) const {
  // The coarsest pyramid level at which the box spans at most 2x2 blocks bounds the bilinear
  // surface; the detail adds at most its full amplitude.
  auto cell = [](double c, double c0, double spacing, int cells) {
    return std::clamp(static_cast<int>(std::floor((c - c0) / spacing)), 0, cells - 1);
  };
  const int i0 = cell(box.min().x(), x0_, spacing_, nx_ - 1);
  const int i1 = cell(box.max().x(), x0_, spacing_, nx_ - 1);
  const int j0 = cell(box.min().y(), y0_, spacing_, ny_ - 1);
  const int j1 = cell(box.max().y(), y0_, spacing_, ny_ - 1);
  int k = 0;
  while (k + 1 < static_cast<int>(levels_.size()) &&
         ((i1 >> k) - (i0 >> k) > 1 || (j1 >> k) - (j0 >> k) > 1))
    ++k;
  const Level& L = levels_[k];
  float l = std::numeric_limits<float>::max(), h = std::numeric_limits<float>::lowest();
  for (int bj = j0 >> k; bj <= std::min(j1 >> k, L.h - 1); ++bj)
    for (int bi = i0 >> k; bi <= std::min(i1 >> k, L.w - 1); ++bi) {
      l = std::min(l, L.lo[static_cast<size_t>(bj) * L.w + bi]);
      h = std::max(h, L.hi[static_cast<size_t>(bj) * L.w + bi]);
    }
  const double amp = detail_ ? detail_->amplitudeBound(detail_->finestWavelength()) : 0.0;
  *lo = l - amp;
  *hi = h + amp;
}

double Heightfield::minWavelengthAt(const Ray& ray, double s) const {
  if (!detail_) return 0.0;
  return geometryWavelength(ray.footprint_per_metre * s);
}

std::optional<TerrainHit> Heightfield::intersect(const Eigen::Vector3d& origin,
                                                 const Eigen::Vector3d& direction,
                                                 double max_distance) const {
  return cast(origin, direction, max_distance, 0.0, 0.0);
}

std::optional<TerrainHit> Heightfield::intersectAtScale(const Eigen::Vector3d& origin,
                                                        const Eigen::Vector3d& direction,
                                                        double max_distance,
                                                        double footprint_per_metre) const {
  // Converged within a twentieth of the footprint at the hit's distance (see hitCell).
  return cast(origin, direction, max_distance, footprint_per_metre, 0.05 * footprint_per_metre);
}

std::optional<TerrainHit> Heightfield::cast(const Eigen::Vector3d& origin,
                                            const Eigen::Vector3d& direction, double max_distance,
                                            double footprint_per_metre, double tolerance) const {
  if (!origin.allFinite() || !direction.allFinite() || !(max_distance > 0.0)) return std::nullopt;
  Ray ray;
  ray.o = origin;
  ray.d = direction;
  ray.inv_d = direction.cwiseInverse();
  ray.footprint_per_metre = footprint_per_metre;
  ray.tolerance = tolerance;
  ray.horizontal = direction.head<2>().norm();
  // Detail bound for the whole ray: the band at distance 0 holds every band further out.
  ray.amplitude = detail_ ? detail_->amplitudeBound(minWavelengthAt(ray, 0.0)) : 0.0;

  const Eigen::AlignedBox2d box = bounds();
  const double amp = ray.amplitude;
  double s_in = 0.0, s_out = max_distance, a, b;
  slab(origin.x(), ray.inv_d.x(), direction.x(), box.min().x(), box.max().x(), &a, &b);
  s_in = std::max(s_in, a);
  s_out = std::min(s_out, b);
  slab(origin.y(), ray.inv_d.y(), direction.y(), box.min().y(), box.max().y(), &a, &b);
  s_in = std::max(s_in, a);
  s_out = std::min(s_out, b);
  slab(origin.z(), ray.inv_d.z(), direction.z(), levels_.back().lo[0] - amp,
       levels_.back().hi[0] + amp, &a, &b);
  s_in = std::max(s_in, a);
  s_out = std::min(s_out, b);
  if (!(s_in <= s_out)) return std::nullopt;
  // An origin under the surface sees nothing (the ray starts inside the ground). The detail
  // is needed only when the origin lies within its amplitude bound of the bilinear grid.
  if (box.contains(origin.head<2>()) &&
      origin.z() < gridHeight(origin.x(), origin.y()) + amp &&
      origin.z() < evalHeight(origin.x(), origin.y(), minWavelengthAt(ray, 0.0), nullptr))
    return std::nullopt;

  double s_hit = 0.0;
  const int top = static_cast<int>(levels_.size()) - 1;
  if (!traverse(ray, top, 0, 0, s_in, s_out, &s_hit)) return std::nullopt;

  TerrainHit hit;
  hit.distance = s_hit;
  hit.point = origin + s_hit * direction;
  if (footprint_per_metre > 0.0) {
    hit.normal = normalAtScale(hit.point.x(), hit.point.y(), footprint_per_metre * s_hit);
  } else {
    hit.normal = normal(hit.point.x(), hit.point.y());
  }
  return hit;
}

bool Heightfield::traverse(const Ray& ray, int level, int ci, int cj, double s_in, double s_out,
                           double* s_hit) const {
  const Level& L = levels_[level];
  const size_t k = static_cast<size_t>(cj) * L.w + ci;
  const double amp = ray.amplitude;
  const double z_a = ray.o.z() + s_in * ray.d.z(), z_b = ray.o.z() + s_out * ray.d.z();
  if (std::min(z_a, z_b) > L.hi[k] + amp) return false;
  if (level == 0) return hitCell(ray, ci, cj, s_in, s_out, s_hit);

  // Children in the order the ray meets them: it starts in the half (per axis) holding its
  // entry point and crosses into the other half at most once per axis.
  const Level& F = levels_[level - 1];
  const int span = 1 << (level - 1);  // cells per child side
  const bool split_x = 2 * ci + 1 < F.w, split_y = 2 * cj + 1 < F.h;
  int a = 0, b = 0;
  double tx = kInf, ty = kInf;
  if (split_x) {
    const double xm = x0_ + static_cast<double>((2 * ci + 1) * span) * spacing_;
    a = ray.o.x() + s_in * ray.d.x() >= xm ? 1 : 0;
    if ((a == 0 && ray.d.x() > 0.0) || (a == 1 && ray.d.x() < 0.0))
      tx = (xm - ray.o.x()) * ray.inv_d.x();
  }
  if (split_y) {
    const double ym = y0_ + static_cast<double>((2 * cj + 1) * span) * spacing_;
    b = ray.o.y() + s_in * ray.d.y() >= ym ? 1 : 0;
    if ((b == 0 && ray.d.y() > 0.0) || (b == 1 && ray.d.y() < 0.0))
      ty = (ym - ray.o.y()) * ray.inv_d.y();
  }
  double cur = s_in;
  for (;;) {
    const double next = std::min(s_out, std::min(tx, ty));
    if (traverse(ray, level - 1, 2 * ci + a, 2 * cj + b, cur, std::max(cur, next), s_hit))
      return true;
    if (next >= s_out) return false;
    if (tx <= ty) {
      a ^= 1;
      tx = kInf;
    } else {
      b ^= 1;
      ty = kInf;
    }
    cur = std::max(cur, next);
  }
}

bool Heightfield::hitCell(const Ray& ray, int ci, int cj, double s0, double s1,
                          double* s_hit) const {
  const double h00 = post(ci, cj), h10 = post(ci + 1, cj);
  const double h01 = post(ci, cj + 1), h11 = post(ci + 1, cj + 1);
  const double k1 = h10 - h00, k2 = h01 - h00, k3 = h00 - h10 - h01 + h11;
  // Cell coordinates u, v in [0, 1] along the ray, t = s - s0.
  const double ua = (ray.o.x() + s0 * ray.d.x() - (x0_ + ci * spacing_)) / spacing_;
  const double va = (ray.o.y() + s0 * ray.d.y() - (y0_ + cj * spacing_)) / spacing_;
  const double du = ray.d.x() / spacing_, dv = ray.d.y() / spacing_;
  const double za = ray.o.z() + s0 * ray.d.z();
  // z(t) - bilinear(t) = C + B t + A t².
  const double C = za - (h00 + k1 * ua + k2 * va + k3 * ua * va);
  const double B = ray.d.z() - (k1 * du + k2 * dv + k3 * (ua * dv + va * du));
  const double A = -k3 * du * dv;
  const double T = s1 - s0;

  const double lambda = minWavelengthAt(ray, s0);
  const double amp = detail_ ? detail_->amplitudeBound(lambda) : 0.0;
  // Where the ray's band leaves out every detail octave (amplitude bound 0, e.g. from high
  // altitude), the surface is the bare bilinear patch.
  if (amp <= 0.0) {
    double t = 0.0;
    if (C > 0.0 && !firstNonPositive(A, B, C, T, &t)) return false;
    *s_hit = s0 + t;
    return true;
  }

  const double tolerance = std::max(1e-6, ray.tolerance * s0);
  double t = 0.0;
  // Enter the envelope bilinear + amp: no root lies before it.
  if (C - amp > 0.0 && !firstNonPositive(A, B, C - amp, T, &t)) return false;
  const double gx = std::max(std::fabs(k1), std::fabs(h11 - h01)) / spacing_;
  const double gy = std::max(std::fabs(k2), std::fabs(h11 - h10)) / spacing_;
  // |dF/ds| <= K along the ray, so a step of F/K never passes the first root. A renderer's
  // ray (footprint > 0) steps with a quarter of the detail's gradient bound instead, which
  // may step over relief thinner than the detail amplitude (sub-pixel) and then bisects.
  const bool exact = ray.footprint_per_metre <= 0.0;
  const double K = std::fabs(ray.d.z()) +
                   ray.horizontal * (std::sqrt(gx * gx + gy * gy) +
                                     (exact ? 1.0 : 0.1) * detail_->gradientBound(lambda));
  auto heightAbove = [&](double tt) {
    const double s = s0 + tt;
    return C + tt * (B + tt * A) -
           detail_->evaluate(ray.o.x() + s * ray.d.x(), ray.o.y() + s * ray.d.y(), lambda, nullptr);
  };
  double t_prev = t;
  for (int iter = 0; iter < 4000; ++iter) {
    const double q = C + t * (B + t * A);  // height above the bilinear patch
    const double F = heightAbove(t);
    if (F < -tolerance) {
      // Stepped below the surface (relaxed steps only): bisect back to it.
      double lo = t_prev, hi = t;
      for (int b = 0; b < 40 && hi - lo > 1e-9 * (1.0 + hi); ++b) {
        const double mid = 0.5 * (lo + hi);
        const double Fm = heightAbove(mid);
        if (std::fabs(Fm) <= tolerance) {
          lo = hi = mid;
          break;
        }
        (Fm > 0.0 ? lo : hi) = mid;
      }
      *s_hit = s0 + 0.5 * (lo + hi);
      return true;
    }
    if (F <= tolerance) {
      *s_hit = s0 + t;
      return true;
    }
    t_prev = t;
    const double g = q - amp;  // above the envelope again: jump to its next entry
    if (g > 0.0) {
      double te = 0.0;
      const double t_lin = t + F / K;
      // The envelope's next entry after t, searched from t on the same quadratic.
      const double Ct = g, Bt = B + 2.0 * A * t;
      if (!firstNonPositive(A, Bt, Ct, T - t, &te)) return false;
      t = std::max(t_lin, t + te);
    } else {
      t += F / K;
    }
    if (t > T) {
      // A relaxed step may leave the cell past a crossing inside it: look at the exit.
      if (exact || heightAbove(T) >= -tolerance) return false;
      t = T;
    }
  }
  *s_hit = s0 + t;
  return true;
}

}  // namespace sirvio::sim

#include "sim/terrain/canyon_terrain.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <thread>

#include "core/error.h"
#include "sim/terrain/value_noise.h"

namespace sirvio::sim {
namespace {

void checkOptions(const TerrainOptions& o) {
  auto fail = [](const std::string& why) { throw Error("", 0, "sim.terrain: " + why); };
  if (!(o.floor_height_m < o.plateau_height_m))
    fail("floor_height_m must be below plateau_height_m");
  if (o.size_m < 8.0 * o.grid_spacing_m) fail("size_m must be at least 8 grid spacings");
  if (o.size_m / o.grid_spacing_m > 16384.0)
    fail("size_m / grid_spacing_m must be at most 16384 posts per side");
  if (o.detail_min_wavelength_m > 2.0 * o.grid_spacing_m)
    fail("detail_min_wavelength_m must not exceed twice grid_spacing_m");
}

// Rows [j0, j1) of work(j), split over up to two threads; every row is independent.
template <class F>
void forRows(int n, F&& work) {
  const int threads = std::max(1u, std::min(2u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (int j = t; j < n; j += threads) work(j);
    });
  for (int j = 0; j < n; j += threads) work(j);
  for (auto& th : pool) th.join();
}

// A meandering centre line in post coordinates, as a random walk of the heading.
std::vector<cv::Point> walk(std::mt19937_64& rng, cv::Point2d start, double heading,
                            double length, double step, double wander, double pull_to) {
  std::normal_distribution<double> turn(0.0, wander);
  std::vector<cv::Point> line;
  cv::Point2d p = start;
  for (double s = 0.0; s <= length; s += step) {
    line.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    heading += turn(rng) - 0.15 * (heading - pull_to);
    p += step * cv::Point2d(std::cos(heading), std::sin(heading));
  }
  return line;
}

}  // namespace

CanyonDetail::CanyonDetail(double first_wavelength, double first_amplitude,
                           double finest_wavelength, uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x5bd1e995ull);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI), shift(0.0, 1000.0);
  double lambda = first_wavelength, amp = first_amplitude;
  for (int k = 0; lambda >= finest_wavelength * (1.0 - 1e-9) || k == 0; ++k) {
    Octave o;
    o.wavelength = lambda;
    o.log_wavelength = std::log2(lambda);
    o.amplitude = amp;
    o.R = Eigen::Rotation2Dd(angle(rng)).toRotationMatrix();
    o.R_scaled = o.R / lambda;
    o.to_gradient = (amp / lambda) * o.R.transpose();
    o.offset = Eigen::Vector2d(shift(rng), shift(rng));
    o.seed = noise::octaveSeed(seed, 100 + k);
    octaves_.push_back(o);
    lambda *= 0.5;
    amp *= 0.5;
  }
  for (const Octave& o : octaves_) {
    canyon_detail_kernel::Octave k;
    k.wavelength = o.wavelength;
    k.log_wavelength = o.log_wavelength;
    k.amplitude = o.amplitude;
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) {
        k.R_scaled[2 * r + c] = o.R_scaled(r, c);
        k.to_gradient[2 * r + c] = o.to_gradient(r, c);
      }
    k.offset[0] = o.offset.x();
    k.offset[1] = o.offset.y();
    k.seed = o.seed;
    kernel_octaves_.push_back(k);
  }
  amplitude_sum_.assign(1, 0.0);
  gradient_sum_.assign(1, 0.0);
  for (const Octave& o : octaves_) {
    amplitude_sum_.push_back(amplitude_sum_.back() + o.amplitude);
    gradient_sum_.push_back(gradient_sum_.back() +
                            noise::kValueNoiseGradientBound * o.amplitude / o.wavelength);
  }
}

double CanyonDetail::evaluate(double x, double y, double min_wavelength,
                              Eigen::Vector2d* gradient) const {
  double h = 0.0;
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  const Eigen::Vector2d p(x, y);
  for (const Octave& o : octaves_) {
    // Fade weight under the band limit: 0 below it, 1 from twice it on, linear in log2
    // between. Octaves run coarse to fine, so only the one in the fade band takes a log.
    if (o.wavelength <= min_wavelength) break;
    const double w =
        o.wavelength >= 2.0 * min_wavelength ? 1.0 : std::log2(o.wavelength / min_wavelength);
    const Eigen::Vector2d q = o.R_scaled * p + o.offset;
    const noise::Sample s = noise::value(q.x(), q.y(), o.seed);
    h += w * o.amplitude * s.v;
    if (gradient) g += w * (o.to_gradient * Eigen::Vector2d(s.dx, s.dy));
  }
  if (gradient) *gradient = g;
  return h;
}

void CanyonDetail::evaluateBatch(const double* x, const double* y, const double* min_wavelength,
                                 double* h, double* gx, double* gy, int n) const {
  canyon_detail_kernel::evaluate(kernel_octaves_.data(), static_cast<int>(kernel_octaves_.size()),
                                 x, y, min_wavelength, h, gx, gy, n);
}

int CanyonDetail::activeOctaves(double min_wavelength) const {
  // Octave k (wavelength λ0 / 2^k) is active while λ_k > min_wavelength.
  const double k = std::ceil(octaves_.front().log_wavelength - std::log2(min_wavelength));
  return static_cast<int>(std::clamp(k, 0.0, static_cast<double>(octaves_.size())));
}

double CanyonDetail::amplitudeBound(double min_wavelength) const {
  return amplitude_sum_[activeOctaves(min_wavelength)];
}

double CanyonDetail::gradientBound(double min_wavelength) const {
  return gradient_sum_[activeOctaves(min_wavelength)];
}

std::vector<float> canyonHeights(const TerrainOptions& o, int* posts_per_side) {
  checkOptions(o);
  const int n = static_cast<int>(std::lround(o.size_m / o.grid_spacing_m)) + 1;
  *posts_per_side = n;
  const double spacing = o.grid_spacing_m;
  const double x0 = -0.5 * (n - 1) * spacing;
  std::mt19937_64 rng(o.seed);

  // Centre lines of the chasma system, rasterized and turned into a distance map.
  cv::Mat lines(n, n, CV_8UC1, cv::Scalar(255));
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double step = 0.01 * n;
  const auto main_line =
      walk(rng, cv::Point2d(-0.1 * n, n * (0.4 + 0.2 * uni(rng))), 0.0, 1.2 * n, step, 0.12, 0.0);
  cv::polylines(lines, std::vector<std::vector<cv::Point>>{main_line}, false, cv::Scalar(0), 1);
  for (int b = 0; b < o.canyon_branches; ++b) {
    const size_t at = static_cast<size_t>((0.15 + 0.7 * uni(rng)) * (main_line.size() - 1));
    const double side = uni(rng) < 0.5 ? -1.0 : 1.0;
    const double heading = side * (0.5 + 0.7 * uni(rng));
    const auto branch = walk(rng, cv::Point2d(main_line[at]), heading, (0.2 + 0.25 * uni(rng)) * n,
                             step, 0.15, heading);
    cv::polylines(lines, std::vector<std::vector<cv::Point>>{branch}, false, cv::Scalar(0), 1);
  }
  cv::Mat dist;
  cv::distanceTransform(lines, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);

  const uint32_t s_warp_x = noise::octaveSeed(o.seed, 1), s_warp_y = noise::octaveSeed(o.seed, 2);
  const uint32_t s_width = noise::octaveSeed(o.seed, 3), s_plateau = noise::octaveSeed(o.seed, 4);
  std::vector<float> heights(static_cast<size_t>(n) * n);
  const double relief = o.plateau_height_m - o.floor_height_m;
  const double largest = 10240.0, smallest = 4.0 * spacing;
  struct RoughOctave {
    double wavelength, amplitude;
    uint32_t seed;
  };
  std::vector<RoughOctave> rough;
  for (double lam = largest; lam >= smallest; lam *= 0.5)
    rough.push_back({lam, o.roughness_m * std::pow(lam / largest, 0.9),
                     noise::octaveSeed(o.seed, 10 + static_cast<int>(rough.size()))});
  forRows(n, [&](int j) {
    for (int i = 0; i < n; ++i) {
      const double x = x0 + i * spacing, y = x0 + j * spacing;
      // Domain warp: wall lines wander into spurs and re-entrant gullies.
      double wx = 0.0, wy = 0.0;
      for (double lam = 12000.0, amp = 1800.0; lam >= 1500.0; lam *= 0.5, amp *= 0.45) {
        wx += amp * noise::value(x / lam, y / lam, s_warp_x).v;
        wy += amp * noise::value(x / lam + 71.3, y / lam - 13.7, s_warp_y).v;
      }
      const double pi = std::clamp((x + wx - x0) / spacing, 0.0, n - 1.0);
      const double pj = std::clamp((y + wy - x0) / spacing, 0.0, n - 1.0);
      const int ii = std::min(static_cast<int>(pi), n - 2), jj = std::min(static_cast<int>(pj), n - 2);
      const double u = pi - ii, v = pj - jj;
      const double d_posts = (1 - u) * (1 - v) * dist.at<float>(jj, ii) +
                             u * (1 - v) * dist.at<float>(jj, ii + 1) +
                             (1 - u) * v * dist.at<float>(jj + 1, ii) +
                             u * v * dist.at<float>(jj + 1, ii + 1);
      const double half_width =
          o.canyon_floor_half_width_m * (1.0 + 0.35 * noise::value(x / 25000.0, y / 25000.0, s_width).v);
      const double t = (d_posts * spacing - half_width) / o.canyon_wall_width_m;
      const double profile = noise::smoothstep(0.0, 1.0, t);
      double h = o.floor_height_m + relief * profile;
      // Plateau undulation, fBm roughness (self-affine, H = 0.9) down to 4 grid spacings.
      h += 0.4 * o.roughness_m * noise::value(x / 30000.0, y / 30000.0, s_plateau).v;
      for (size_t k = 0; k < rough.size(); ++k) {
        const RoughOctave& r = rough[k];
        h += r.amplitude * noise::value(x / r.wavelength + 0.37 * k, y / r.wavelength - 0.61 * k,
                                        r.seed).v;
      }
      heights[static_cast<size_t>(j) * n + i] = static_cast<float>(h);
    }
  });

  // Craters: cumulative size-frequency N(>R) ∝ R^-2 from 2.5 grid spacings to 10 km.
  const double area_100km2 = o.size_m * o.size_m / 1e8;
  const double r_min = 2.5 * spacing, r_max = 10000.0;
  const double expected = o.crater_density * area_100km2 * std::pow(1000.0 / r_min, 2.0);
  std::poisson_distribution<long> count(std::max(expected, 0.0));
  const long craters = expected > 0.0 ? count(rng) : 0;
  for (long c = 0; c < craters; ++c) {
    const double R = r_min / std::sqrt(1.0 - uni(rng));
    const double cx = x0 + uni(rng) * o.size_m, cy = x0 + uni(rng) * o.size_m;
    if (R > r_max) continue;
    // Mars craters: depth/diameter about 0.2 for simple craters, shallower for complex ones.
    const double depth = R < 1000.0 ? 0.4 * R : 400.0 * std::pow(R / 1000.0, 0.4);
    const double rim = 0.2 * depth;
    const double reach = 3.0 * R;
    const int i0 = std::max(0, static_cast<int>((cx - reach - x0) / spacing));
    const int i1 = std::min(n - 1, static_cast<int>((cx + reach - x0) / spacing) + 1);
    const int j0 = std::max(0, static_cast<int>((cy - reach - x0) / spacing));
    const int j1 = std::min(n - 1, static_cast<int>((cy + reach - x0) / spacing) + 1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double r = std::hypot(x0 + i * spacing - cx, x0 + j * spacing - cy) / R;
        if (r >= 3.0) continue;
        // Parabolic bowl inside the rim, ejecta blanket falling as r^-3 outside.
        const double dh = r < 1.0 ? -depth + (depth + rim) * r * r
                                  : rim * (1.0 / (r * r * r) - 1.0 / 27.0) / (1.0 - 1.0 / 27.0);
        heights[static_cast<size_t>(j) * n + i] += static_cast<float>(dh);
      }
  }
  return heights;
}

std::shared_ptr<const Heightfield> makeCanyonTerrain(const TerrainOptions& options) {
  int n = 0;
  std::vector<float> heights = canyonHeights(options, &n);
  const double spacing = options.grid_spacing_m;
  std::shared_ptr<const HeightDetail> detail;
  if (options.detail_amplitude_m > 0.0)
    detail = std::make_shared<CanyonDetail>(2.0 * spacing, options.detail_amplitude_m,
                                            options.detail_min_wavelength_m, options.seed);
  const double x0 = -0.5 * (n - 1) * spacing;
  return std::make_shared<Heightfield>(n, n, x0, x0, spacing, std::move(heights), detail);
}

}  // namespace sirvio::sim

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <vector>

#include "sim/render/albedo.h"
#include "sim/terrain/value_noise.h"

namespace sirvio::sim {
namespace {

const Eigen::Vector3d kSun = Eigen::Vector3d(0.7, 0.4, 0.57).normalized();

struct Samples {
  std::vector<double> x, y, footprint;
  void add(double px, double py, double f) {
    x.push_back(px);
    y.push_back(py);
    footprint.push_back(f);
  }
  int size() const { return static_cast<int>(x.size()); }
};

std::vector<double> batch(const Albedo& albedo, const Samples& s) {
  std::vector<double> out(s.x.size());
  albedo.values(s.x.data(), s.y.data(), s.footprint.data(), out.data(), s.size());
  return out;
}

// Random pixels over the ±41 km canyon with footprints from 5 cm to 60 m (log-uniform), and
// image-like rows: 640 pixels at a spacing of one footprint, some across the 4096 m grid.
Samples mixedPixels() {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> place(-41000.0, 41000.0), heading(0.0, 2.0 * M_PI);
  std::uniform_real_distribution<double> log_fp(std::log(0.05), std::log(60.0));
  Samples s;
  for (int i = 0; i < 3000; ++i) s.add(place(rng), place(rng), std::exp(log_fp(rng)));
  for (double f : {0.3, 0.6, 2.0, 30.0}) {
    const double x0 = f < 1.0 ? 4096.0 * 3 - 100.0 : place(rng), y0 = place(rng);
    const double a = heading(rng);
    for (int u = 0; u < 640; ++u) s.add(x0 + u * f * std::cos(a), y0 + u * f * std::sin(a), f);
  }
  return s;
}

TEST(Albedo, LaneHashEqualsTheScalarHash) {
  using U = uint32_t __attribute__((vector_size(16)));
  using I = int32_t __attribute__((vector_size(16)));
  const I x = {-41000, -1, 0, 2147483647}, y = {7, 123456, -5, -2147483647 - 1};
  const U h = noise::hashLanes<U>(x, y, 0x1234567u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(h[k], noise::hash(x[k], y[k], 0x1234567u));
}

TEST(Albedo, BatchEqualsPerPixelValueBitForBit) {
  const Albedo albedo(AlbedoOptions{}, kSun);
  const Samples s = mixedPixels();
  const std::vector<double> all = batch(albedo, s);
  int differing = 0;
  for (int i = 0; i < s.size(); ++i) {
    const double v = albedo.value(s.x[i], s.y[i], s.footprint[i]);
    differing += std::memcmp(&v, &all[i], sizeof v) != 0;
  }
  EXPECT_EQ(differing, 0);
}

TEST(Albedo, PixelValueDoesNotDependOnTheBatch) {
  const Albedo albedo(AlbedoOptions{}, kSun);
  const Samples s = mixedPixels();
  const std::vector<double> all = batch(albedo, s);
  // The same pixels in batches of every size from 1 to 300, in reverse order and each next
  // to a pixel of much smaller footprint (which switches fine octaves on for the batch).
  std::mt19937_64 rng(5);
  int differing = 0;
  for (int start = 0, n = 1; start < s.size(); start += n, n = n % 300 + 7) {
    const int m = std::min(n, s.size() - start);
    Samples b;
    for (int i = start + m - 1; i >= start; --i) b.add(s.x[i], s.y[i], s.footprint[i]);
    b.add(s.x[start] + 1000.0 * std::generate_canonical<double, 53>(rng), s.y[start], 0.02);
    const std::vector<double> out = batch(albedo, b);
    for (int k = 0; k < m; ++k)
      differing += std::memcmp(&out[k], &all[start + m - 1 - k], sizeof(double)) != 0;
  }
  EXPECT_EQ(differing, 0);
}

// The layers darken a little more than they brighten (shadows, shaded bowls): the mean over
// the canyon is 0.955 base, as the per-pixel implementation before the batch kernel gave
// (0.5255 for base 0.55, same seed and samples). The coarsest layers vary over 4 km, so
// 80 km x 80 km hold ~400 independent cells: the mean is known to ~1e-3, and 1.5e-2 leaves
// room for other seeds while a lost or unbalanced layer (e.g. rocks without their fade,
// +-0.45 contrast) moves it by more.
TEST(Albedo, ValuesLieInZeroOneAndAverageNearTheBase) {
  for (const uint64_t seed : {11u, 12u}) {
    double ratio[2];
    for (int k = 0; k < 2; ++k) {
      AlbedoOptions options;
      options.seed = seed;
      options.base = k == 0 ? 0.55 : 0.3;
      const Albedo albedo(options, kSun);
      std::mt19937_64 rng(9);
      std::uniform_real_distribution<double> place(-40000.0, 40000.0);
      Samples s;
      for (int i = 0; i < 200000; ++i) s.add(place(rng), place(rng), 1.0);
      const std::vector<double> a = batch(albedo, s);
      for (double v : a) {
        ASSERT_GT(v, 0.0);
        ASSERT_LE(v, 1.0);
      }
      ratio[k] = std::accumulate(a.begin(), a.end(), 0.0) / a.size() / options.base;
      EXPECT_NEAR(ratio[k], 0.955, 0.015) << "seed " << seed << " base " << options.base;
    }
    // Multiplicative layers: the base only scales (the clamp to [0.01, 1] is almost never hit).
    EXPECT_NEAR(ratio[0], ratio[1], 1e-3);
  }
}

// Std of a - b.
double diffStd(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0, s2 = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double d = a[i] - b[i];
    s += d;
    s2 += d * d;
  }
  const double m = s / a.size();
  return std::sqrt(std::max(0.0, s2 / a.size() - m * m));
}

// A row of `n` pixels of footprint f at spacing f, and the same row box-filtered: each pixel
// the mean of 4 x 4 samples of footprint f / 4 spread over it.
struct Row {
  std::vector<double> pixel, box, point;
};
Row row(const Albedo& albedo, double x0, double y0, double f, int n) {
  Samples px, fine, pt;
  for (int u = 0; u < n; ++u) {
    px.add(x0 + u * f, y0, f);
    pt.add(x0 + u * f, y0, 0.01);  // point samples: what no band limit would give
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        fine.add(x0 + (u + (i - 1.5) / 4) * f, y0 + (j - 1.5) / 4 * f, f / 4);
  }
  Row r{batch(albedo, px), std::vector<double>(n, 0.0), batch(albedo, pt)};
  const std::vector<double> a = batch(albedo, fine);
  for (int u = 0; u < n; ++u)
    for (int k = 0; k < 16; ++k) r.box[u] += a[16 * u + k] / 16.0;
  return r;
}

// std of consecutive differences.
double neighbourStd(const std::vector<double>& a) {
  return diffStd(std::vector<double>(a.begin() + 1, a.end()),
                 std::vector<double>(a.begin(), a.end() - 1));
}

// A pixel must show the mean of what it covers: its value stays close to the box filter of
// 4 x 4 finer pixels over it, and the pixel-to-pixel variation stays bounded, at every
// footprint from 40 m (12 km altitude) to 0.5 m, at four places. Point samples (what an
// implementation without band limit gives; a layer left unlimited gives part of it) are the
// yardstick where the footprint hides much detail (>= 5 m). Measured: the band-limited row is
// 0.010-0.046 from its box filter and at most 0.34 of the point samples' distance for
// footprints >= 5 m; its neighbour differences are 0.028-0.071, at most 0.31 of the point
// samples' for footprints >= 5 m; the row's std is 0.049-0.13.
TEST(Albedo, BandLimitedFromFortyMetresToHalfAMetre) {
  const Albedo albedo(AlbedoOptions{}, kSun);
  for (double f : {40.0, 20.0, 10.0, 5.0, 2.0, 1.0, 0.5}) {
    for (const double y0 : {7890.1, -30111.7, 100.0, 22222.2}) {
      SCOPED_TRACE(testing::Message() << "footprint " << f << " y0 " << y0);
      const Row r = row(albedo, -12345.6, y0, f, 2000);
      const double to_box = diffStd(r.pixel, r.box), neighbour = neighbourStd(r.pixel);
      EXPECT_LT(to_box, 0.06);
      EXPECT_LT(neighbour, 0.09);
      if (f >= 5.0) {
        EXPECT_LT(to_box, 0.45 * diffStd(r.point, r.box));
        EXPECT_LT(neighbour, 0.45 * neighbourStd(r.point));
      }
      // Not blurred away either: the texture keeps its contrast at every footprint.
      EXPECT_GT(diffStd(r.pixel, std::vector<double>(r.pixel.size(), 0.0)), 0.03);
    }
  }
}

}  // namespace
}  // namespace sirvio::sim

// Nanoseconds per pixel of the procedural albedo on image rows of 640 pixels, the way the
// renderer asks for it: a row spread over ~400 m at a 0.6 m footprint (200 m altitude) and
// over ~20 km at a 30 m footprint (12000 m altitude); the per-pixel value() loop against the
// batch values().
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "sim/render/albedo.h"

namespace {

constexpr int kRowPixels = 640;
constexpr int kRows = 64;

// kRows rows at random places and headings within the ±41 km canyon, pixel spacing = row
// length / 640, the footprint growing by 10% from the row's centre to its ends (incidence).
struct Rows {
  std::vector<double> x, y, footprint;
  Rows(double length_m, double footprint_m) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> place(-40000.0, 40000.0), heading(0.0, 2.0 * M_PI);
    for (int r = 0; r < kRows; ++r) {
      const double x0 = place(rng), y0 = place(rng), a = heading(rng);
      for (int u = 0; u < kRowPixels; ++u) {
        const double s = (u - 0.5 * kRowPixels) / kRowPixels;
        x.push_back(x0 + s * length_m * std::cos(a));
        y.push_back(y0 + s * length_m * std::sin(a));
        footprint.push_back(footprint_m * (1.0 + 0.4 * s * s));
      }
    }
  }
};

const sirvio::sim::Albedo& albedo() {
  static const sirvio::sim::Albedo a(sirvio::sim::AlbedoOptions{},
                                     Eigen::Vector3d(0.7, 0.4, 0.57).normalized());
  return a;
}

const Rows& rows(int altitude_m) {
  static const Rows low(400.0, 0.6), high(20000.0, 30.0);
  return altitude_m == 200 ? low : high;
}

void setCounters(benchmark::State& state) {
  // Seconds per pixel, printed with an SI prefix ("40n" = 40 ns).
  state.counters["per_pixel"] = benchmark::Counter(
      kRows * kRowPixels,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_AlbedoValue(benchmark::State& state) {
  const Rows& p = rows(static_cast<int>(state.range(0)));
  const auto& a = albedo();
  std::vector<double> out(p.x.size());
  for (auto _ : state) {
    for (size_t i = 0; i < p.x.size(); ++i) out[i] = a.value(p.x[i], p.y[i], p.footprint[i]);
    benchmark::DoNotOptimize(out.data());
  }
  setCounters(state);
}

void BM_AlbedoValues(benchmark::State& state) {
  const Rows& p = rows(static_cast<int>(state.range(0)));
  const auto& a = albedo();
  std::vector<double> out(p.x.size());
  for (auto _ : state) {
    for (int r = 0; r < kRows; ++r) {
      const size_t o = static_cast<size_t>(r) * kRowPixels;
      a.values(&p.x[o], &p.y[o], &p.footprint[o], &out[o], kRowPixels);
    }
    benchmark::DoNotOptimize(out.data());
  }
  setCounters(state);
}

}  // namespace

BENCHMARK(BM_AlbedoValue)->ArgName("altitude_m")->Arg(200)->Arg(12000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AlbedoValues)->ArgName("altitude_m")->Arg(200)->Arg(12000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

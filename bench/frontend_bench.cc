// Front-end cost per 640×480 image with about 150 tracked features, on one core
// (cv::setNumThreads(1)). Images: a synthetic textured sequence (drifting, zooming view of
// the test texture), or the first 60 images of a dataset when SIRVIO_BENCH_DATASET names
// one (e.g. a sirvio_sim descent). The sequence plays forwards then backwards so that motion
// stays smooth while the benchmark loops.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/core/utility.hpp>
#include <optional>
#include <vector>

#include "core/dataset.h"
#include "frontend/feature_tracker.h"
#include "frontend/min_eigen_score.h"
#include "frontend/template_aligner.h"
#include "test/support/synthetic_images.h"

namespace {

struct Frames {
  std::vector<cv::Mat> images;
  std::vector<std::optional<sirvio::RangeSample>> ranges;
  sirvio::SensorOptions sensors;
  int fast_threshold = 20;
  bool from_dataset = false;
};

const Frames& frames() {
  static const Frames f = [] {
    Frames out;
    if (const char* path = std::getenv("SIRVIO_BENCH_DATASET")) {
      sirvio::DatasetReader reader(path);
      out.sensors = reader.sensors();
      out.from_dataset = true;
      sirvio::DatasetEvent e;
      std::optional<sirvio::RangeSample> last_range;
      while (out.images.size() < 60 && reader.next(&e)) {
        if (e.kind == sirvio::DatasetEvent::Kind::kRange) last_range = e.range;
        if (e.kind != sirvio::DatasetEvent::Kind::kImage) continue;
        out.images.push_back(e.image.image);
        out.ranges.push_back(last_range);
      }
      return out;
    }
    // The smooth synthetic texture has softer corners than rendered ground.
    out.fast_threshold = 8;
    const auto tex = sirvio::test::makeTexture(640 + 200, 480 + 200, 3);
    for (int k = 0; k < 30; ++k) {
      const double s = 1.0 + 0.003 * k;
      const cv::Matx33d H = sirvio::test::translation(320, 240) *
                            cv::Matx33d(s, 0, 0, 0, s, 0, 0, 0, 1) *
                            sirvio::test::translation(-320 - 100 + 1.5 * k, -240 - 100 + 0.8 * k);
      out.images.push_back(sirvio::test::view(tex, H, 640, 480));
      out.ranges.push_back(sirvio::RangeSample{0.1 * k, 1000.0});
    }
    return out;
  }();
  return f;
}

sirvio::FrontendOptions benchOptions() {
  sirvio::FrontendOptions o;
  o.fast_threshold = frames().fast_threshold;
  o.max_features = 150;
  return o;
}

// The index of the k-th image of the ping-pong sequence.
size_t pingPong(size_t k, size_t n) {
  const size_t period = 2 * (n - 1);
  const size_t i = k % period;
  return i < n ? i : period - i;
}

// Argument: drift correction (template alignment) on (1) or off (0).
void BM_FeatureTrackerTrack(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frames& f = frames();
  auto options = benchOptions();
  options.drift_correction.enabled = state.range(0) != 0;
  sirvio::FeatureTracker tracker(options, f.sensors);
  size_t k = 0, observations = 0;
  double t = 0.0;
  // Warm up: the first image only detects.
  tracker.track(sirvio::ImageFrame{t, f.images[0]}, f.ranges[0]);
  for (auto _ : state) {
    ++k;
    t += 0.1;
    const size_t i = pingPong(k, f.images.size());
    std::optional<sirvio::RangeSample> r = f.ranges[i];
    if (r) r->t = t;
    const auto out = tracker.track(sirvio::ImageFrame{t, f.images[i]}, r);
    observations += out.obs.size();
    benchmark::DoNotOptimize(out);
  }
  state.counters["tracks"] = benchmark::Counter(static_cast<double>(observations) / k);
  state.counters["range_features"] = static_cast<double>(tracker.rangeFeatures().size());
  state.counters["alignments"] = benchmark::Counter(static_cast<double>(tracker.alignments()) / k);
  state.SetLabel(f.from_dataset ? "dataset images" : "synthetic images");
}
BENCHMARK(BM_FeatureTrackerTrack)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->MinTime(3.0);

void BM_BuildPyramid(benchmark::State& state) {
  cv::setNumThreads(1);
  sirvio::KltTracker klt(benchOptions());
  for (auto _ : state) benchmark::DoNotOptimize(klt.buildPyramid(frames().images[0]));
}
BENCHMARK(BM_BuildPyramid)->Unit(benchmark::kMillisecond);

void BM_Klt150(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto o = benchOptions();
  sirvio::KltTracker klt(o);
  sirvio::GridFastDetector detector(o);
  const auto a = klt.buildPyramid(frames().images[0]), b = klt.buildPyramid(frames().images[1]);
  const auto pts = detector.detect(frames().images[0], {}, 150);
  std::vector<cv::Point2f> to;
  std::vector<bool> ok;
  for (auto _ : state) {
    klt.track(a, b, pts, &to, &ok);
    benchmark::DoNotOptimize(ok);
  }
  state.counters["points"] = static_cast<double>(pts.size());
}
BENCHMARK(BM_Klt150)->Unit(benchmark::kMillisecond);

// One affine ECC alignment of a 150-corner set's templates between two images.
void BM_TemplateAlign150(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto o = benchOptions();
  sirvio::TemplateAligner aligner(o.drift_correction);
  sirvio::KltTracker klt(o);
  sirvio::GridFastDetector detector(o);
  const cv::Mat& a = frames().images[0];
  const cv::Mat& b = frames().images[1];
  const auto pts = detector.detect(a, {}, 150);
  std::vector<cv::Point2f> to;
  std::vector<bool> ok;
  klt.track(klt.buildPyramid(a), klt.buildPyramid(b), pts, &to, &ok);
  std::vector<sirvio::TrackTemplate> templates;
  for (const auto& p : pts) templates.push_back(aligner.capture(a, p));
  size_t aligned = 0;
  for (auto _ : state) {
    for (size_t i = 0; i < pts.size(); ++i) {
      sirvio::TrackTemplate t = templates[i];
      aligned += ok[i] && aligner.align(b, to[i], &t).ok;
    }
  }
  state.counters["points"] = static_cast<double>(pts.size());
  state.counters["aligned"] = benchmark::Counter(static_cast<double>(aligned),
                                                 benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_TemplateAlign150)->Unit(benchmark::kMillisecond);

void BM_GridFastFullRefill(benchmark::State& state) {
  cv::setNumThreads(1);
  sirvio::GridFastDetector detector(benchOptions());
  for (auto _ : state) benchmark::DoNotOptimize(detector.detect(frames().images[0], {}, 150));
}
BENCHMARK(BM_GridFastFullRefill)->Unit(benchmark::kMillisecond);

void BM_MinEigenScore9(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(
        sirvio::minEigenScore(frames().images[0], Eigen::Vector2d(320, 240), 9));
}
BENCHMARK(BM_MinEigenScore9)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

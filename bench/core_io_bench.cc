// Throughput of core/'s file I/O: parsing a dataset's CSV indices, streaming its images,
// writing IMU rows, reading FrameTracks. Run: build-*/bench/core_io_bench
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/dataset.h"
#include "core/tracks_io.h"

namespace sirvio {
namespace {

namespace fs = std::filesystem;

constexpr int kImuRows = 100000;  // 500 s at 200 Hz
constexpr int kImages = 50;       // 640x480 textured PNGs

// The benchmark's scratch folder, written once and removed at exit.
class Scratch {
 public:
  Scratch() : root_(fs::temp_directory_path() / ("sirvio_core_io_bench_" + std::to_string(::getpid()))) {
    fs::remove_all(root_);
    std::mt19937_64 rng(1);
    std::normal_distribution<double> n(0.0, 1.0);
    {
      DatasetWriter imu_only((root_ / "imu").string(), SensorOptions{}, false);
      for (int k = 0; k < kImuRows; ++k)
        imu_only.addImu({k * 0.005, Eigen::Vector3d(n(rng), n(rng), n(rng)),
                         Eigen::Vector3d(n(rng), n(rng), n(rng))});
      imu_only.close();
    }
    {
      DatasetWriter images((root_ / "images").string(), SensorOptions{}, false);
      cv::Mat image(480, 640, CV_8UC1);
      for (int k = 0; k < kImages; ++k) {
        cv::randu(image, 0, 255);
        cv::GaussianBlur(image, image, cv::Size(3, 3), 0.0);
        images.addImage({k * 0.1, image});
      }
      images.close();
    }
    FrameTracksWriter tracks((root_ / "tracks.csv").string(), false);
    for (int k = 0; k < 1000; ++k) {
      FrameTracks f;
      f.t = k * 0.1;
      f.range = RangeSample{f.t, 12000.0 - 5.6 * k};
      for (int i = 0; i < 15; ++i) {
        Observation o;
        o.track_id = k / 10 * 15 + i;
        o.uv = Eigen::Vector2d(n(rng), n(rng));
        o.track_length = 1 + k % 10;
        f.obs.push_back(o);
      }
      tracks.write(f);
    }
    tracks.close();
  }
  ~Scratch() {
    std::error_code ignored;
    fs::remove_all(root_, ignored);
  }
  std::string operator/(const char* name) const { return (root_ / name).string(); }

 private:
  fs::path root_;
};

const Scratch& scratch() {
  static const Scratch s;
  return s;
}

void BM_ReadImuIndex(benchmark::State& state) {
  const std::string root = scratch() / "imu";
  for (auto _ : state) {
    DatasetReader reader(root);
    benchmark::DoNotOptimize(reader.imuCount());
  }
  state.SetItemsProcessed(state.iterations() * kImuRows);
}
BENCHMARK(BM_ReadImuIndex)->Unit(benchmark::kMillisecond);

void BM_StreamImages(benchmark::State& state) {
  const std::string root = scratch() / "images";
  for (auto _ : state) {
    DatasetReader reader(root);
    DatasetEvent e;
    while (reader.next(&e)) benchmark::DoNotOptimize(e.image.image.data);
  }
  state.SetItemsProcessed(state.iterations() * kImages);
}
BENCHMARK(BM_StreamImages)->Unit(benchmark::kMillisecond);

void BM_WriteImu(benchmark::State& state) {
  const std::string root = scratch() / "write";
  int64_t rows = 0;
  for (auto _ : state) {
    DatasetWriter writer(root, SensorOptions{}, true);
    for (int k = 0; k < 10000; ++k)
      writer.addImu({k * 0.005, Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(1.0, 2.0, 3.721)});
    writer.close();
    rows += 10000;
  }
  state.SetItemsProcessed(rows);
}
BENCHMARK(BM_WriteImu)->Unit(benchmark::kMillisecond);

void BM_ReadFrameTracks(benchmark::State& state) {
  const std::string path = scratch() / "tracks.csv";
  for (auto _ : state) benchmark::DoNotOptimize(readFrameTracks(path).size());
  state.SetItemsProcessed(state.iterations() * 15000);
}
BENCHMARK(BM_ReadFrameTracks)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sirvio

BENCHMARK_MAIN();

// Prints a dataset's summary (sensors, counts, time spans, rates) and validates all of it:
// every CSV row, every sensor.yaml key and, unless --check_images=false, every image.
// Exits non-zero on the first problem, printing where it is.
#include <gflags/gflags.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "apps/app_support.h"
#include "core/config.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/tracks_io.h"

DEFINE_string(config, "", "YAML config whose sensors section gives what the dataset does not");
DEFINE_bool(check_images, true, "load and check every image (slower)");

namespace {

// Time span and mean rate of one stream.
struct StreamStats {
  size_t count = 0;
  double first = 0.0, last = 0.0, max_gap = 0.0;

  void add(double t) {
    if (count > 0) max_gap = std::max(max_gap, t - last);
    if (count == 0) first = t;
    last = t;
    ++count;
  }
  void print(const char* name) const {
    if (count == 0) {
      std::printf("  %-13s none\n", name);
      return;
    }
    const double span = last - first;
    std::printf("  %-13s %8zu   %.9f .. %.9f s   span %.3f s   rate %.3f Hz   max gap %.6f s\n",
                name, count, first, last, span, span > 0.0 ? (count - 1) / span : 0.0, max_gap);
  }
};

std::vector<std::string> config_sets;

int run(const std::string& root) {
  sirvio::SensorOptions defaults;
  sirvio::apps::loadConfig(FLAGS_config, config_sets).read("sensors", defaults);
  sirvio::DatasetReader reader(root, defaults);

  StreamStats imu, images, ranges, ground_truth;
  sirvio::DatasetEvent e;
  if (FLAGS_check_images) {
    while (reader.next(&e)) {
      switch (e.kind) {
        case sirvio::DatasetEvent::Kind::kImu: imu.add(e.imu.t); break;
        case sirvio::DatasetEvent::Kind::kRange: ranges.add(e.range.t); break;
        case sirvio::DatasetEvent::Kind::kImage: images.add(e.image.t); break;
      }
    }
  }
  for (const auto& s : reader.groundTruth()) ground_truth.add(s.t);

  std::printf("dataset %s\n", root.c_str());
  std::cout << sirvio::printConfig("sensors", reader.sensors());
  std::printf("streams:\n");
  if (FLAGS_check_images) {
    imu.print("imu0");
    images.print("cam0");
    ranges.print("lrf0");
  } else {
    std::printf("  imu0 %zu, cam0 %zu, lrf0 %zu (images not checked)\n", reader.imuCount(),
                reader.imageCount(), reader.rangeCount());
  }
  ground_truth.print("ground truth");
  if (!reader.hasRange()) std::printf("  no lrf0/: visual-inertial only\n");

  // The simulator's feature mode writes FrameTracks beside the sensor folders.
  namespace fs = std::filesystem;
  const fs::path mav0 = fs::is_directory(fs::path(root) / "mav0") ? fs::path(root) / "mav0" : fs::path(root);
  const fs::path tracks = mav0 / "tracks0" / "data.csv";
  if (fs::is_regular_file(tracks)) {
    StreamStats frames;
    size_t observations = 0;
    for (const auto& f : sirvio::readFrameTracks(tracks.string())) {
      frames.add(f.t);
      observations += f.obs.size();
    }
    frames.print("tracks0");
    std::printf("  tracks0 observations %zu\n", observations);
  }
  std::printf("ok\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sirvio::apps::FlagSpellings flags(argc, argv);
  const char* synopsis =
      "sirvio_dataset_info [--config FILE] [--check_images=false] [--set s.k=v ...] DATASET";
  const int stop = sirvio::apps::parseCommandLine(
      flags, "sirvio_dataset_info", synopsis,
      "sirvio_dataset_info --config config/mahd.yaml build/demo/descent", __FILE__, true);
  if (stop >= 0) return stop;
  if (*flags.argc() != 2) {
    std::fprintf(stderr, "usage: %s\n", synopsis);
    return 2;
  }
  config_sets = flags.sets();
  const std::string dataset = (*flags.argv())[1];
  return sirvio::apps::runReportingErrors("sirvio_dataset_info", [&] { return run(dataset); });
}

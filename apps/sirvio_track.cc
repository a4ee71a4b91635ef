// Runs the front-end alone on a dataset (EuRoC layout, with or without lrf0/) and writes
//   OUT/tracks.csv    FrameTracks (core/tracks_io.h), every observation of every image
//   OUT/scores.csv    the range-feature score per image (paper Fig. 7)
//   OUT/frontend.yaml the frontend options used
//   OUT/images/       every K-th image with its tracks (--draw_every K): ordinary green,
//                     range features red (paper Fig. 6), the LRF pixel as a yellow cross
//   OUT/track_errors.csv  with --truth_config (a dataset sirvio_sim wrote, and the config it
//                     was written with): every observation's distance from the true
//                     projection of its track's first-frame terrain point (sim/track_truth.h)
// Progress goes to stderr. An existing OUT is refused unless --overwrite.
#include <gflags/gflags.h>

#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "apps/app_support.h"
#include "core/config.h"
#include "core/csv.h"
#include "core/dataset.h"
#include "core/ground_truth.h"
#include "core/measurement_source.h"
#include "core/error.h"
#include "core/tracks_io.h"
#include "frontend/feature_tracker.h"
#include "frontend/frame_stream.h"
#include "sim/render/terrain_renderer.h"
#include "sim/simulation.h"
#include "sim/terrain/terrain_factory.h"
#include "sim/track_truth.h"

DEFINE_string(dataset, "", "dataset folder (SEQ or SEQ/mav0)");
DEFINE_string(out, "", "output folder");
DEFINE_string(config, "", "YAML config: its sensors section fills what the dataset does not "
                          "give, its frontend section sets the tracker");
DEFINE_bool(overwrite, false, "replace an existing output folder's files");
DEFINE_int32(draw_every, 0, "write every K-th image with tracks drawn; 0: none");
DEFINE_bool(use_gyro, true, "seed KLT and RANSAC with the gyro rotation between images");
DEFINE_double(range_tolerance, 0.005, "s; an LRF reading this close to an image belongs to it");
DEFINE_string(truth_config, "", "the sirvio_sim config that wrote the dataset: measure every "
                                "track against the true terrain and poses");

namespace {

namespace fs = std::filesystem;

struct Trail {
  std::deque<cv::Point2f> points;
  bool is_range_feature = false;
  int last_seen = 0;
};

void draw(const cv::Mat& grey, const sirvio::FrameTracks& frame,
          const std::vector<Eigen::Vector2d>& pixels, const sirvio::ScoreSample& score,
          const std::map<uint64_t, Trail>& trails, const std::string& path) {
  cv::Mat img;
  cv::cvtColor(grey, img, cv::COLOR_GRAY2BGR);
  const cv::Scalar green(0, 220, 0), red(0, 0, 255), yellow(0, 230, 230);
  for (size_t i = 0; i < frame.obs.size(); ++i) {
    const auto it = trails.find(frame.obs[i].track_id);
    if (it == trails.end()) continue;
    const Trail& trail = it->second;
    const cv::Scalar colour = trail.is_range_feature ? red : green;
    for (size_t k = 1; k < trail.points.size(); ++k)
      cv::line(img, trail.points[k - 1], trail.points[k], colour, 1, cv::LINE_AA);
    cv::circle(img, cv::Point2f(pixels[i].x(), pixels[i].y()), trail.is_range_feature ? 5 : 3,
               colour, trail.is_range_feature ? 2 : 1, cv::LINE_AA);
  }
  if (score.lrf_px.allFinite()) {
    const cv::Point2f c(score.lrf_px.x(), score.lrf_px.y());
    cv::drawMarker(img, c, yellow, cv::MARKER_CROSS, 12, 1, cv::LINE_AA);
  }
  char text[160];
  std::snprintf(text, sizeof text, "t %.2f s  tracks %zu  score %.0f%s", frame.t, frame.obs.size(),
                score.score, frame.range ? "" : "  no LRF");
  cv::putText(img, text, cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, yellow, 1, cv::LINE_AA);
  if (!cv::imwrite(path, img)) throw sirvio::Error(path, 0, "cannot write image");
}

std::vector<std::string> config_sets;

int run() {
  if (FLAGS_dataset.empty() || FLAGS_out.empty())
    throw sirvio::Error("--dataset and --out are required");
  if (FLAGS_draw_every < 0) throw sirvio::Error("--draw_every must be >= 0");

  sirvio::SensorOptions sensor_defaults;
  sirvio::FrontendOptions options;
  {
    const auto config = sirvio::apps::loadConfig(FLAGS_config, config_sets);
    config.read("sensors", sensor_defaults);
    config.read("frontend", options);
  }
  options.validate(FLAGS_config.empty() ? "defaults" : FLAGS_config);
  sirvio::DatasetSource source(FLAGS_dataset, sensor_defaults);
  const sirvio::DatasetReader& reader = source.reader();
  const sirvio::SensorOptions& sensors = reader.sensors();
  if (source.yieldsTracks())
    throw sirvio::Error(FLAGS_dataset, 0, "holds FrameTracks (tracks0/), no images to track");
  // Only --truth_config needs the ground truth (and its checks).
  const sirvio::GroundTruth ground_truth(
      FLAGS_truth_config.empty() ? std::vector<sirvio::NavState>() : reader.groundTruth(),
      FLAGS_dataset);

  const fs::path out(FLAGS_out);
  if (fs::exists(out) && !FLAGS_overwrite)
    throw sirvio::Error(out.string(), 0, "exists; pass --overwrite to replace its files");
  fs::create_directories(out);
  if (FLAGS_draw_every > 0) fs::create_directories(out / "images");
  {
    std::ofstream yaml(out / "frontend.yaml");
    yaml << sirvio::printConfig("frontend", options);
    if (!yaml) throw sirvio::Error((out / "frontend.yaml").string(), 0, "cannot write");
  }

  // Ground truth for simulated datasets: the terrain and renderer the images came from.
  std::shared_ptr<const sirvio::sim::Terrain> terrain;
  std::unique_ptr<sirvio::sim::TerrainRenderer> renderer;
  std::unique_ptr<sirvio::sim::TrackTruth> truth;
  std::ofstream errors_csv;
  const std::string errors_path = (out / "track_errors.csv").string();
  if (!FLAGS_truth_config.empty()) {
    if (!reader.hasGroundTruth())
      throw sirvio::Error(FLAGS_dataset, 0, "--truth_config needs the dataset's ground truth");
    sirvio::sim::SimOptions sim;
    sirvio::ConfigFile::load(FLAGS_truth_config).read("sim", sim);
    terrain = sirvio::sim::makeTerrain(sim.terrain);
    renderer = std::make_unique<sirvio::sim::TerrainRenderer>(terrain, sim.render);
    truth = std::make_unique<sirvio::sim::TrackTruth>(*renderer, sensors.camera.camera());
    sirvio::csv::openOutput(errors_path, FLAGS_overwrite, errors_csv);
    errors_csv << "#timestamp [ns],track_id,track_length,error [px]\n";
  }

  sirvio::FeatureTracker tracker(options, sensors);
  sirvio::FrameStream stream(source, sensors, FLAGS_range_tolerance);
  sirvio::FrameTracksWriter writer((out / "tracks.csv").string(), FLAGS_overwrite);
  std::map<uint64_t, Trail> trails;
  const size_t total = reader.imageCount();
  size_t frames = 0, observations = 0, frames_with_range = 0;

  auto process = [&](const sirvio::StreamFrame& frame) {
    const sirvio::ImageFrame& image = frame.image;
    const auto& range = frame.range;
    auto rotation = frame.R_prev_curr;
    if (!FLAGS_use_gyro) rotation.reset();
    const sirvio::FrameTracks tracks = tracker.track(image, range, rotation);
    writer.write(tracks);
    observations += tracks.obs.size();
    frames_with_range += range.has_value();

    const auto& pixels = tracker.lastPixels();
    if (truth) {
      const Eigen::Isometry3d T_WC =
          ground_truth.pose(image.t) * sensors.camera.T_IC;
      for (const auto& e : truth->observe(tracks, pixels, T_WC))
        errors_csv << sirvio::toNanoseconds(e.t) << ',' << e.track_id << ',' << e.track_length
                   << ',' << sirvio::csv::formatDouble(e.pixels) << '\n';
    }
    for (size_t i = 0; i < tracks.obs.size(); ++i) {
      Trail& trail = trails[tracks.obs[i].track_id];
      trail.is_range_feature = tracks.obs[i].is_range_feature;
      trail.last_seen = static_cast<int>(frames);
      trail.points.emplace_back(pixels[i].x(), pixels[i].y());
      if (trail.points.size() > 12) trail.points.pop_front();
    }
    for (auto it = trails.begin(); it != trails.end();)
      it = it->second.last_seen < static_cast<int>(frames) ? trails.erase(it) : std::next(it);
    if (FLAGS_draw_every > 0 && frames % FLAGS_draw_every == 0) {
      const std::string name = std::to_string(sirvio::toNanoseconds(image.t)) + ".png";
      draw(image.image, tracks, pixels, tracker.scores().back(), trails,
           (out / "images" / name).string());
    }
    ++frames;
    if (frames % 50 == 0 || frames == total)
      std::fprintf(stderr, "\rframe %zu/%zu  t %.2f s  tracks %zu  range features %zu   ",
                   frames, total, image.t, tracks.obs.size(), tracker.rangeFeatures().size());
  };

  sirvio::StreamEvent e;
  while (stream.next(&e))
    if (e.kind == sirvio::StreamEvent::Kind::kFrame) process(e.frame);
  writer.close();
  std::fprintf(stderr, "\n");
  sirvio::writeScoreSeries((out / "scores.csv").string(), tracker.scores(), FLAGS_overwrite);

  std::printf("frames %zu (%zu with an LRF reading)\n", frames, frames_with_range);
  std::printf("observations %zu, %.1f per frame\n", observations,
              frames ? double(observations) / frames : 0.0);
  size_t triggered = 0;
  for (const auto& s : tracker.scores()) triggered += s.triggered;
  std::printf("range features %zu (selector fired %zu times)\n", tracker.rangeFeatures().size(),
              triggered);
  if (truth) {
    sirvio::csv::closeOutput(errors_path, errors_csv);
    const auto s = truth->summary();
    std::printf("track error vs truth: %zu tracks, %zu observations, median %.3f px, "
                "95%% %.3f px, max %.2f px; %zu observations (%zu tracks) over 3 px\n",
                s.tracks, s.observations, s.median, s.p95, s.max, s.observations_over_3px,
                s.tracks_over_3px);
  }
  std::printf("wrote %s\n", out.string().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sirvio::apps::FlagSpellings flags(argc, argv);
  const int stop = sirvio::apps::parseCommandLine(
      flags, "sirvio_track",
      "sirvio_track --dataset DIR --out DIR [--config FILE] [--overwrite] [--draw_every K] "
      "[--truth_config SIM_CONFIG] [--set section.key=value ...]",
      "sirvio_track --dataset build/demo/descent --out /tmp/tracks --config config/mahd.yaml "
      "--truth_config config/canyon_descent.yaml --draw_every 100",
      __FILE__);
  if (stop >= 0) return stop;
  config_sets = flags.sets();
  return sirvio::apps::runReportingErrors("sirvio_track", run);
}

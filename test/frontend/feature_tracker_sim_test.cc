// The front-end on rendered Mars images with known poses and terrain (sim/): track accuracy
// against the true projection of each feature's first-frame terrain point, and range
// features against the terrain under the beam.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "core/config.h"
#include "frontend/feature_tracker.h"
#include "frontend/frame_inputs.h"
#include "sim/render/terrain_renderer.h"
#include "sim/simulation.h"

namespace sirvio {
namespace {

struct SimFrame {
  double t;
  Eigen::Isometry3d T_WC;
  FrameTracks tracks;
  std::vector<Eigen::Vector2d> pixels;
};

struct SimRun {
  SensorOptions sensors;
  FrontendOptions frontend;
  std::shared_ptr<const sim::Terrain> terrain;
  std::unique_ptr<sim::TerrainRenderer> renderer;
  std::vector<SimFrame> frames;
  std::vector<RangeFeatureRecord> range_features;
  std::vector<ScoreSample> scores;
};

// A slice of a MAHD descent over the canyon terrain (config/mahd.yaml), 1500 m above the
// landing point, on a 320×240 camera with the paper's 90° field of view so that the test
// renders quickly; the tracker runs with its defaults except for the smaller image.
const SimRun& simRun() {
  static const SimRun run = [] {
    SimRun r;
    const auto config = ConfigFile::load(std::string(SIRVIO_SOURCE_DIR) + "/config/mahd.yaml");
    config.read("sensors", r.sensors);
    sim::SimOptions sim;
    config.read("sim", sim);
    config.read("frontend", r.frontend);
    r.sensors.camera.width = 320;
    r.sensors.camera.height = 240;
    r.frontend.max_features = 100;
    // The ground near the image centre of this slice scores about 100–140; a threshold below
    // that lets condition (2), the peak, decide.
    r.frontend.selector.threshold = 50.0;
    sim.mode = "images";
    sim.duration = 3.0;
    sim.trajectory.start_altitude = 1500.0;
    sim.render.threads = 1;
    sim::SimulationStream stream(sim, r.sensors, 5);
    r.terrain = stream.terrain();
    r.renderer = std::make_unique<sim::TerrainRenderer>(r.terrain, sim.render);

    FeatureTracker tracker(r.frontend, r.sensors);
    FrameInputs inputs(r.sensors);
    sim::SimEvent e;
    while (stream.next(&e)) {
      if (e.kind == sim::SimEvent::Kind::kImu) inputs.addImu(e.imu);
      if (e.kind == sim::SimEvent::Kind::kRange) inputs.addRange(e.range);
      if (e.kind != sim::SimEvent::Kind::kImage) continue;
      const double t = e.image.t;
      // The stream delivers an image's range before the image itself.
      const auto range = inputs.takeRangeAt(t);
      const auto rotation = inputs.takeRotationSincePrevious(t);
      SimFrame f{t, stream.T_WC(t), tracker.track(e.image, range, rotation), {}};
      f.pixels = tracker.lastPixels();
      r.frames.push_back(std::move(f));
    }
    r.range_features = tracker.rangeFeatures();
    r.scores = tracker.scores();
    return r;
  }();
  return run;
}

// True when the terrain distance changes by more than 10 % inside the KLT window around uv:
// the patch the tracker matches then holds an occlusion boundary (a rim over far ground), so
// it follows no single surface point.
bool onDepthEdge(const SimRun& run, const PinholeCamera& cam, const Eigen::Isometry3d& T_WC,
                 const Eigen::Vector2d& uv, double distance) {
  const int half = run.frontend.window_size / 2;
  const int step = std::max(1, half / 2);
  for (int dx = -half; dx <= half; dx += step)
    for (int dy = -half; dy <= half; dy += step) {
      const auto h = run.renderer->pixelHit(cam, T_WC, uv + Eigen::Vector2d(dx, dy));
      if (!h || std::abs(h->distance - distance) > 0.1 * distance) return true;
    }
  return false;
}

TEST(FeatureTrackerSim, TracksFollowTheTrueProjectionOfTheirTerrainPoint) {
  const SimRun& run = simRun();
  const PinholeCamera cam = run.sensors.camera.camera();
  ASSERT_GE(run.frames.size(), 30u);
  struct Truth {
    Eigen::Vector3d point_W;  // the track's first-frame terrain point
    bool depth_edge;
  };
  std::map<uint64_t, Truth> truth;
  std::vector<double> err;
  double worst_surface = 0.0;
  size_t edge_tracks = 0, beyond_3px = 0;
  for (const auto& f : run.frames) {
    int ordinary = 0;
    for (size_t i = 0; i < f.tracks.obs.size(); ++i) {
      const auto& o = f.tracks.obs[i];
      ordinary += !o.is_range_feature;
      if (o.is_range_feature) continue;  // checked against the beam below
      if (o.track_length == 1) {
        if (const auto hit = run.renderer->pixelHit(cam, f.T_WC, f.pixels[i])) {
          const bool edge = onDepthEdge(run, cam, f.T_WC, f.pixels[i], hit->distance);
          truth[o.track_id] = {hit->point, edge};
          edge_tracks += edge;
        }
        continue;
      }
      const auto it = truth.find(o.track_id);
      if (it == truth.end()) continue;
      Eigen::Vector2d uv;
      ASSERT_TRUE(cam.project(f.T_WC.inverse() * it->second.point_W, &uv));
      err.push_back((uv - f.pixels[i]).norm());
      beyond_3px += err.back() > 3.0;
      if (!it->second.depth_edge) worst_surface = std::max(worst_surface, err.back());
    }
    // FAST corners per frame: the rendered ground must feed the grid at this altitude.
    EXPECT_GE(ordinary, 0.5 * run.frontend.max_features) << "t " << f.t;
  }
  ASSERT_GT(err.size(), 1000u);
  std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
  std::printf("sim slice: %zu tracks with a terrain point, %zu later observations, median %.3f px, "
              "worst off a depth jump %.2f px, %zu observations over 3 px, %zu depth-jump tracks\n",
              truth.size(), err.size(), err[err.size() / 2], worst_surface, beyond_3px, edge_tracks);
  EXPECT_LT(err[err.size() / 2], 0.3);
  // No track that survives RANSAC is 3 px off its terrain point (the bound): zoom
  // drift is corrected against each track's first patch, and an occlusion junction on this
  // slice stays under 3 px too (docs/frontend.md, "Limits", on why junctions in general are
  // no check's to catch). Tracks on one surface stay far below it.
  EXPECT_EQ(beyond_3px, 0u);
  EXPECT_LT(worst_surface, 1.0);  // 0.40 px
  // FAST favours rims, and a 21 px window around a corner often reaches one: 22 of 103
  // tracks here. Most must still lie on one surface.
  EXPECT_LT(static_cast<double>(edge_tracks), 0.3 * truth.size());
}

TEST(FeatureTrackerSim, RangeFeaturesLieOnTheTerrainUnderTheBeam) {
  const SimRun& run = simRun();
  const PinholeCamera cam = run.sensors.camera.camera();
  const LrfBeam beam(run.sensors.lrf.T_CL);
  const double sigma = run.sensors.lrf.sigma;
  ASSERT_GE(run.range_features.size(), 1u);
  std::map<uint64_t, Eigen::Vector3d> point_W;
  for (const auto& r : run.range_features) {
    const auto f = std::find_if(run.frames.begin(), run.frames.end(),
                                [&](const SimFrame& s) { return s.t == r.t_created; });
    ASSERT_NE(f, run.frames.end());
    // The measured range puts the point on the terrain, within 3σ of the LRF noise.
    const Eigen::Vector3d origin_W = f->T_WC * beam.origin_C();
    const Eigen::Vector3d dir_W = f->T_WC.linear() * beam.direction_C();
    const auto hit = run.terrain->intersect(origin_W, dir_W, 20000.0);
    ASSERT_TRUE(hit);
    EXPECT_NEAR(r.range, hit->distance, 3.0 * sigma) << "range feature " << r.track_id;
    point_W[r.track_id] = hit->point;
  }
  int longest = 0;
  std::vector<double> err;
  for (const auto& f : run.frames)
    for (size_t i = 0; i < f.tracks.obs.size(); ++i) {
      const auto& o = f.tracks.obs[i];
      if (!o.is_range_feature) continue;
      longest = std::max(longest, o.track_length);
      Eigen::Vector2d uv;
      ASSERT_TRUE(cam.project(f.T_WC.inverse() * point_W.at(o.track_id), &uv));
      err.push_back((uv - f.pixels[i]).norm());
    }
  EXPECT_GE(longest, run.frontend.min_track_length);
  ASSERT_FALSE(err.empty());
  EXPECT_LT(*std::max_element(err.begin(), err.end()), 1.0);
}

}  // namespace
}  // namespace sirvio

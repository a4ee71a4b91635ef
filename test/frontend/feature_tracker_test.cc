#include "frontend/feature_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "core/error.h"
#include "test/support/synthetic_images.h"

namespace sirvio {
namespace {

using test::apply;

constexpr int kW = 640, kH = 480;

// A drifting, slowly zooming and turning view of a texture: frame k shows it through H_k.
struct Sequence {
  test::Texture texture = test::makeTexture(kW + 200, kH + 200, 21);
  cv::Matx33d H(int k) const {
    const double s = 1.0 + 0.003 * k, a = 0.0015 * k;
    const cv::Matx33d about_centre = test::translation(kW / 2.0, kH / 2.0) *
                                     cv::Matx33d(s * std::cos(a), -s * std::sin(a), 0,
                                                 s * std::sin(a), s * std::cos(a), 0, 0, 0, 1) *
                                     test::translation(-kW / 2.0, -kH / 2.0);
    return about_centre * test::translation(-100 + 1.3 * k, -100 + 0.7 * k);
  }
  cv::Mat image(int k) const { return test::view(texture, H(k), kW, kH); }
};

const Sequence& sequence() {
  static const Sequence s;
  return s;
}

SensorOptions sensors() { return SensorOptions{}; }  // 640×480, 90° FOV, LRF on the axis

FrontendOptions options() {
  FrontendOptions o;
  o.fast_threshold = 8;  // the smooth test texture has softer corners than real ground
  o.selector.threshold = 0.0;  // every strict peak of the score triggers
  o.selector.lookahead = 3;
  o.selector.min_separation_px = 0.0;  // every trigger creates a feature
  return o;
}

struct TrackerRun {
  std::vector<FrameTracks> frames;
  std::vector<std::vector<Eigen::Vector2d>> pixels;
  std::vector<ScoreSample> scores;
  std::vector<RangeFeatureRecord> range_features;
};

TrackerRun runSequence(int n, const FrontendOptions& o, bool every_frame_ranged = true) {
  FeatureTracker tracker(o, sensors());
  TrackerRun run;
  for (int k = 0; k < n; ++k) {
    std::optional<RangeSample> range;
    if (every_frame_ranged || k % 2 == 0) range = RangeSample{0.1 * k, 1000.0 - k};
    run.frames.push_back(tracker.track(ImageFrame{0.1 * k, sequence().image(k)}, range));
    run.pixels.push_back(tracker.lastPixels());
  }
  run.scores = tracker.scores();
  run.range_features = tracker.rangeFeatures();
  return run;
}

const TrackerRun& standardRun() {
  static const TrackerRun run = runSequence(24, options());
  return run;
}

TEST(FeatureTracker, TracksMatchTheTrueMotion) {
  const TrackerRun& run = standardRun();
  const auto& seq = sequence();
  const PinholeCamera cam = sensors().camera.camera();
  std::map<uint64_t, std::pair<int, cv::Point2d>> first;  // id → (frame, pixel)
  std::map<uint64_t, int> last_length;
  std::vector<double> err;
  for (size_t k = 0; k < run.frames.size(); ++k) {
    const auto& f = run.frames[k];
    ASSERT_EQ(f.obs.size(), run.pixels[k].size());
    EXPECT_DOUBLE_EQ(f.t, 0.1 * k);
    for (size_t i = 0; i < f.obs.size(); ++i) {
      const auto& o = f.obs[i];
      const Eigen::Vector2d& px = run.pixels[k][i];
      // uv is the undistorted normalized coordinate of the tracked pixel.
      EXPECT_LT((o.uv - cam.pixelToNormalized(px)).norm(), 1e-12);
      if (!first.count(o.track_id)) {
        first[o.track_id] = {static_cast<int>(k), cv::Point2d(px.x(), px.y())};
        if (!o.is_range_feature) {
          EXPECT_EQ(o.track_length, 1);
        }
      } else {
        // Stable id: the length grows by one per frame, without gaps.
        EXPECT_EQ(o.track_length, last_length[o.track_id] + 1) << "track " << o.track_id;
        const auto& [k0, p0] = first[o.track_id];
        const cv::Point2d truth = apply(seq.H(k) * seq.H(k0).inv(), p0);
        err.push_back(cv::norm(cv::Point2d(px.x(), px.y()) - truth));
      }
      last_length[o.track_id] = o.track_length;
    }
  }
  ASSERT_GT(err.size(), 1000u);
  std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
  EXPECT_LT(err[err.size() / 2], 0.1);
  EXPECT_LT(*std::max_element(err.begin(), err.end()), 1.0);
}

TEST(FeatureTracker, KeepsAboutMaxFeaturesSpreadOverTheGrid) {
  const TrackerRun& run = standardRun();
  const FrontendOptions o = options();
  for (size_t k = 0; k < run.frames.size(); ++k) {
    int ordinary = 0;
    std::vector<int> tiles(o.grid_rows * o.grid_cols, 0);
    for (size_t i = 0; i < run.frames[k].obs.size(); ++i) {
      if (run.frames[k].obs[i].is_range_feature) continue;
      ++ordinary;
      const auto& px = run.pixels[k][i];
      ++tiles[std::min(o.grid_rows - 1, int(px.y() * o.grid_rows / kH)) * o.grid_cols +
              std::min(o.grid_cols - 1, int(px.x() * o.grid_cols / kW))];
    }
    EXPECT_LE(ordinary, o.max_features);
    EXPECT_GE(ordinary, 0.9 * o.max_features) << "frame " << k;
    EXPECT_GE(*std::min_element(tiles.begin(), tiles.end()), 3) << "frame " << k;
  }
}

TEST(FeatureTracker, RangeFeaturesEnterWithTheirHistoryAndRange) {
  const TrackerRun& run = standardRun();
  const auto& seq = sequence();
  const int n = options().selector.lookahead;
  ASSERT_GE(run.range_features.size(), 1u);
  std::map<uint64_t, const RangeFeatureRecord*> records;
  for (const auto& r : run.range_features) records[r.track_id] = &r;
  int checked = 0;
  for (size_t k = 0; k < run.frames.size(); ++k) {
    for (size_t i = 0; i < run.frames[k].obs.size(); ++i) {
      const auto& o = run.frames[k].obs[i];
      if (!o.is_range_feature) continue;
      ASSERT_TRUE(records.count(o.track_id));
      const RangeFeatureRecord& r = *records[o.track_id];
      const int k0 = static_cast<int>(std::lround(r.t_created / 0.1));
      // Created at the LRF pixel (the principal point) of its frame, with that frame's range.
      EXPECT_NEAR(r.pixels.front().x(), 320.0, 1e-9);
      EXPECT_NEAR(r.pixels.front().y(), 240.0, 1e-9);
      EXPECT_DOUBLE_EQ(o.range, 1000.0 - k0);
      EXPECT_EQ(o.track_length, static_cast<int>(k) - k0 + 1);
      EXPECT_GE(o.track_length, n + 1);
      EXPECT_TRUE(run.scores[k0].triggered && run.scores[k0].created);
      const cv::Point2d truth = apply(seq.H(k) * seq.H(k0).inv(), cv::Point2d(320, 240));
      EXPECT_LT(cv::norm(cv::Point2d(run.pixels[k][i].x(), run.pixels[k][i].y()) - truth), 0.3);
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
  // Every trigger of the score series is a strict peak over the next N scores.
  for (size_t k = 0; k < run.scores.size(); ++k) {
    if (!run.scores[k].triggered) continue;
    for (int i = 1; i <= n; ++i) EXPECT_GT(run.scores[k].score, run.scores[k + i].score);
  }
}

TEST(FeatureTracker, MinSeparationSuppressesDuplicateRangeFeatures) {
  FrontendOptions o = options();
  o.selector.min_separation_px = 1000.0;  // at most one live range feature
  const TrackerRun run = runSequence(24, o);
  size_t triggered = 0, created = 0;
  for (const auto& s : run.scores) {
    triggered += s.triggered;
    created += s.created;
  }
  EXPECT_EQ(created, run.range_features.size());
  EXPECT_GE(created, 1u);
  EXPECT_LT(created, triggered);
  for (const auto& f : run.frames)
    EXPECT_LE(std::count_if(f.obs.begin(), f.obs.end(),
                            [](const Observation& ob) { return ob.is_range_feature; }),
              1);
}

TEST(FeatureTracker, NoLrfReadingNoRangeFeature) {
  const TrackerRun run = runSequence(14, options(), false);
  for (size_t k = 0; k < run.scores.size(); ++k)
    if (run.scores[k].created) {
      EXPECT_TRUE(run.scores[k].has_range) << k;
    }
  for (const auto& r : run.range_features)
    EXPECT_EQ(std::lround(r.t_created / 0.1) % 2, 0);

  // No reading at all: tracking goes on, no range feature ever appears.
  FeatureTracker tracker(options(), sensors());
  for (int k = 0; k < 10; ++k) {
    const FrameTracks f = tracker.track(ImageFrame{0.1 * k, sequence().image(k)}, std::nullopt);
    EXPECT_FALSE(f.range.has_value());
    EXPECT_GT(f.obs.size(), 100u);
    for (const auto& o : f.obs) EXPECT_FALSE(o.is_range_feature);
  }
  EXPECT_TRUE(tracker.rangeFeatures().empty());
}

TEST(FeatureTracker, RangeFeaturesNeverCostAnOrdinarySlot) {
  FrontendOptions o = options();
  o.max_features = 20;
  o.grid_rows = 2;
  o.grid_cols = 2;
  const TrackerRun run = runSequence(20, o);
  int full_with_range = 0;
  for (const auto& f : run.frames) {
    int ordinary = 0, ranged = 0;
    for (const auto& ob : f.obs) (ob.is_range_feature ? ranged : ordinary)++;
    EXPECT_LE(ordinary, 20);
    // A range feature on top of a full budget of ordinary ones.
    full_with_range += ranged > 0 && ordinary == 20;
  }
  EXPECT_GT(full_with_range, 0);
}

TEST(FeatureTracker, MatureTracksKeepsOnlyLongTracks) {
  const TrackerRun& run = standardRun();
  const FrameTracks& f = run.frames.back();
  const FrameTracks m = matureTracks(f, 10);
  EXPECT_EQ(m.t, f.t);
  EXPECT_EQ(m.range.has_value(), f.range.has_value());
  const auto expected = std::count_if(f.obs.begin(), f.obs.end(),
                                      [](const Observation& o) { return o.track_length >= 10; });
  EXPECT_EQ(static_cast<long>(m.obs.size()), expected);
  EXPECT_GT(m.obs.size(), 0u);
  for (const auto& o : m.obs) EXPECT_GE(o.track_length, 10);
  EXPECT_TRUE(matureTracks(run.frames.front(), 2).obs.empty());
}

TEST(FeatureTracker, RotationPriorTracksFastRotation) {
  // A camera turning 2.5° per frame about a tilted axis, seeing the plane at infinity: image
  // motion of ~15–20 px per frame, predicted exactly by the rotation. Near the image edge the
  // view also stretches by up to 8 % per frame, which KLT's translation model follows with a
  // small drift, hence the looser bound than for the descent-like sequence.
  const SensorOptions s = sensors();
  const PinholeCamera cam = s.camera.camera();
  const cv::Matx33d K(cam.fx(), 0, cam.cx(), 0, cam.fy(), cam.cy(), 0, 0, 1);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, 1.0, 0.2).normalized();
  const double step = 2.5 * M_PI / 180.0;
  auto R_C0_Ck = [&](int k) { return Eigen::AngleAxisd(step * k, axis).toRotationMatrix(); };
  // Pixel in frame k of a direction d0 seen in frame 0: K R_Ck_C0 K⁻¹.
  auto H = [&](int k) {
    cv::Matx33d R;
    const Eigen::Matrix3d Rk = R_C0_Ck(k).transpose();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = Rk(r, c);
    return K * R * K.inv() * test::translation(-100, -100);
  };
  FeatureTracker tracker(FrontendOptions{}, s);
  std::map<uint64_t, std::pair<int, cv::Point2d>> first;
  std::vector<double> err;
  size_t survivors_total = 0;
  for (int k = 0; k < 8; ++k) {
    std::optional<Eigen::Quaterniond> R_prev_curr;
    if (k > 0) R_prev_curr = Eigen::Quaterniond(R_C0_Ck(k - 1).transpose() * R_C0_Ck(k));
    const FrameTracks f =
        tracker.track(ImageFrame{0.1 * k, test::view(sequence().texture, H(k), kW, kH)},
                      std::nullopt, R_prev_curr);
    const auto& px = tracker.lastPixels();
    for (size_t i = 0; i < f.obs.size(); ++i) {
      const cv::Point2d p(px[i].x(), px[i].y());
      if (!first.count(f.obs[i].track_id)) {
        first[f.obs[i].track_id] = {k, p};
        continue;
      }
      ++survivors_total;
      const auto& [k0, p0] = first[f.obs[i].track_id];
      err.push_back(cv::norm(p - apply(H(k) * H(k0).inv(), p0)));
    }
  }
  ASSERT_GT(survivors_total, 300u);
  std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
  EXPECT_LT(err[err.size() / 2], 0.25);
}

TEST(FeatureTracker, UndistortsEurocCamera) {
  // EuRoC cam0 (752x480, strong radial-tangential distortion): the images are a drifting
  // pinhole view remapped through the distortion, so in undistorted normalized coordinates
  // the motion is the known homography.
  SensorOptions s;
  s.camera.width = 752;
  s.camera.height = 480;
  s.camera.fx = 458.654;
  s.camera.fy = 457.296;
  s.camera.cx = 367.215;
  s.camera.cy = 248.375;
  s.camera.distortion = Eigen::Vector4d(-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05);
  const PinholeCamera cam = s.camera.camera();
  const cv::Matx33d K(cam.fx(), 0, cam.cx(), 0, cam.fy(), cam.cy(), 0, 0, 1);
  cv::Mat map_x(480, 752, CV_32FC1), map_y(480, 752, CV_32FC1);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 752; ++x) {
      const Eigen::Vector2d xy = cam.pixelToNormalized(Eigen::Vector2d(x, y));
      map_x.at<float>(y, x) = static_cast<float>(cam.fx() * xy.x() + cam.cx());
      map_y.at<float>(y, x) = static_cast<float>(cam.fy() * xy.y() + cam.cy());
    }
  const test::Texture tex = test::makeTexture(752 + 200, 480 + 200, 31);
  auto H = [](int k) { return test::translation(-100 + 1.1 * k, -100 - 0.6 * k); };
  FrontendOptions o;
  o.fast_threshold = 8;
  FeatureTracker tracker(o, s);
  std::map<uint64_t, std::pair<int, Eigen::Vector2d>> first;
  std::vector<double> err;
  for (int k = 0; k < 10; ++k) {
    cv::Mat distorted;
    cv::remap(test::view(tex, H(k), 752, 480), distorted, map_x, map_y, cv::INTER_CUBIC,
              cv::BORDER_CONSTANT, cv::Scalar(0));
    const FrameTracks f = tracker.track(ImageFrame{0.05 * k, distorted}, std::nullopt);
    if (k > 0) {
      EXPECT_GT(f.obs.size(), 100u);
    }
    for (const auto& ob : f.obs) {
      if (!first.count(ob.track_id)) {
        first[ob.track_id] = {k, ob.uv};
        continue;
      }
      const auto& [k0, uv0] = first[ob.track_id];
      const cv::Point2d p0(cam.fx() * uv0.x() + cam.cx(), cam.fy() * uv0.y() + cam.cy());
      const cv::Point2d p = apply(H(k) * H(k0).inv(), p0);
      const Eigen::Vector2d uv_true((p.x - cam.cx()) / cam.fx(), (p.y - cam.cy()) / cam.fy());
      err.push_back((ob.uv - uv_true).norm() * cam.fx());
    }
  }
  ASSERT_GT(err.size(), 500u);
  std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
  EXPECT_LT(err[err.size() / 2], 0.2);  // in undistorted pixels
}

TEST(FeatureTracker, BadInputIsAnError) {
  FeatureTracker tracker(options(), sensors());
  EXPECT_THROW(tracker.track(ImageFrame{0.0, cv::Mat()}, std::nullopt), Error);
  EXPECT_THROW(tracker.track(ImageFrame{0.0, cv::Mat(240, 320, CV_8UC1, cv::Scalar(9))},
                             std::nullopt),
               Error);
  EXPECT_THROW(tracker.track(ImageFrame{0.0, cv::Mat(kH, kW, CV_8UC3, cv::Scalar(9, 9, 9))},
                             std::nullopt),
               Error);
  EXPECT_THROW(tracker.track(ImageFrame{0.0, cv::Mat(kH, kW, CV_16UC1, cv::Scalar(9))},
                             std::nullopt),
               Error);
  const cv::Mat good = sequence().image(0);
  EXPECT_THROW(tracker.track(ImageFrame{0.0, good}, RangeSample{0.0, NAN}), Error);
  EXPECT_THROW(tracker.track(ImageFrame{0.0, good}, RangeSample{0.0, -3.0}), Error);
  EXPECT_NO_THROW(tracker.track(ImageFrame{1.0, good}, RangeSample{1.0, 500.0}));
  // Time must increase.
  EXPECT_THROW(tracker.track(ImageFrame{1.0, good}, std::nullopt), Error);
  EXPECT_THROW(tracker.track(ImageFrame{0.5, good}, std::nullopt), Error);
  // A message names the problem.
  try {
    tracker.track(ImageFrame{2.0, cv::Mat(kH, kW, CV_8UC3, cv::Scalar(0, 0, 0))}, std::nullopt);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("grey"), std::string::npos) << e.what();
  }
  // A uniform image is valid input and simply has no features.
  EXPECT_TRUE(tracker.track(ImageFrame{3.0, cv::Mat(kH, kW, CV_8UC1, cv::Scalar(90))},
                            RangeSample{3.0, 500.0})
                  .obs.empty());
}

TEST(FeatureTracker, OddSelectorWindowRequired) {
  FrontendOptions o;
  o.selector.window = 8;
  EXPECT_THROW(FeatureTracker(o, sensors()), Error);
}

}  // namespace
}  // namespace sirvio

#include "frontend/template_aligner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "frontend/feature_tracker.h"
#include "frontend/grid_fast_detector.h"
#include "test/support/synthetic_images.h"

namespace sirvio {
namespace {

using test::apply;
using test::median;

constexpr int kW = 640, kH = 480;

FrontendOptions options(bool correct) {
  FrontendOptions o;
  o.fast_threshold = 8;  // the smooth test texture has softer corners than real ground
  o.selector.enabled = false;
  o.drift_correction.enabled = correct;
  return o;
}

// The texture under H_k = zoom by 1.01^k about the image point (330, 250) (near, not on, the
// principal point), k = 0..frames-1: a camera descending at constant speed onto flat ground.
cv::Matx33d zoom(int k) {
  const double s = std::pow(1.01, k);
  return test::translation(330, 250) * cv::Matx33d(s, 0, 0, 0, s, 0, 0, 0, 1) *
         test::translation(-330 - 50, -250 - 50);
}

struct SequenceErrors {
  std::vector<double> last;  // error in the last image of each track seen in every image
  size_t tracks_from_first = 0;
};

// Runs a tracker over images k = 0..n-1 of the sequence `H(k)` (identity gyro rotation: the
// camera does not rotate) and measures each track that lives from the first image to the
// last against the true position H(k) H(0)⁻¹ p₀ of its first pixel p₀.
template <class Homography>
SequenceErrors run(FeatureTracker* tracker, const test::Texture& tex, int n, Homography H,
                   std::vector<double>* every = nullptr) {
  std::map<uint64_t, cv::Point2f> first;
  SequenceErrors out;
  for (int k = 0; k < n; ++k) {
    const cv::Mat image = test::view(tex, H(k), kW, kH);
    const FrameTracks f = tracker->track(ImageFrame{0.1 * k, image}, std::nullopt,
                                         Eigen::Quaterniond::Identity());
    const cv::Matx33d H_0k = H(k) * H(0).inv();
    for (size_t i = 0; i < f.obs.size(); ++i) {
      const cv::Point2f px(static_cast<float>(tracker->lastPixels()[i].x()),
                           static_cast<float>(tracker->lastPixels()[i].y()));
      if (k == 0) {
        first[f.obs[i].track_id] = px;
        continue;
      }
      const auto it = first.find(f.obs[i].track_id);
      if (it == first.end()) continue;
      const double e = cv::norm(px - apply(H_0k, it->second));
      if (every) every->push_back(e);
      if (k == n - 1) out.last.push_back(e);
    }
  }
  out.tracks_from_first = out.last.size();
  return out;
}

// KLT's translation-only model is biased under zoom and frame-to-frame tracking sums the
// bias; re-aligning each track to its first patch with an affine warp removes it. 60 images
// of 1 % zoom each, 1.82x in all.
TEST(TemplateAligner, RemovesKltDriftOnAZoomSequence) {
  const test::Texture tex = test::makeTexture(kW + 100, kH + 100, 21);
  FeatureTracker plain(options(false), SensorOptions{});
  FrontendOptions o = options(true);
  o.drift_correction.max_scale = 2.0;  // keep the tracks to the end (1.82x)
  FeatureTracker corrected(o, SensorOptions{});
  const SequenceErrors a = run(&plain, tex, 61, zoom);
  const SequenceErrors b = run(&corrected, tex, 61, zoom);
  ASSERT_GE(a.tracks_from_first, 20u);
  ASSERT_GE(b.tracks_from_first, 20u);
  const double med_a = median(a.last), med_b = median(b.last);
  const double max_b = *std::max_element(b.last.begin(), b.last.end());
  std::printf("zoom 1.82x: plain KLT %zu tracks, median %.3f px, max %.3f px; corrected %zu "
              "tracks, median %.3f px, max %.3f px, %zu alignments\n",
              a.tracks_from_first, med_a, *std::max_element(a.last.begin(), a.last.end()),
              b.tracks_from_first, med_b, max_b, corrected.alignments());
  // Measured: plain KLT median 1.38 px (max 3.5); corrected median 0.11 px, max 0.37 px.
  // What is left is the drift since the last alignment (up to scale_step = 2 % of zoom) and
  // ECC's own error on the interpolated views; a broken correction leaves KLT's 1.4 px.
  EXPECT_GT(med_a, 0.8);  // the effect: plain KLT has drifted
  EXPECT_LT(med_b, 0.15);
  EXPECT_LT(max_b, 0.5);
  EXPECT_GT(corrected.alignments(), 0u);
}

// Past max_scale the track retires (the warp's scale is the track's own zoom).
TEST(TemplateAligner, RetiresTracksPastMaxScale) {
  const test::Texture tex = test::makeTexture(kW + 100, kH + 100, 21);
  FrontendOptions o = options(true);
  o.drift_correction.max_scale = 1.3;
  FeatureTracker tracker(o, SensorOptions{});
  const SequenceErrors r = run(&tracker, tex, 61, zoom);
  EXPECT_EQ(r.tracks_from_first, 0u);  // 1.82x > 1.3x: none of the first tracks is left
  EXPECT_GT(tracker.scaleRetirements(), 20u);
}

// Without zoom the correction has nothing to correct: on a static camera, aligning every
// image moves no track by more than 0.05 px and drops none (border_px keeps every footprint
// inside the image).
TEST(TemplateAligner, LeavesTracksOnAStaticSequenceInPlace) {
  const test::Texture tex = test::makeTexture(kW + 100, kH + 100, 22);
  FrontendOptions o = options(true);
  o.drift_correction.every_frames = 1;
  o.drift_correction.max_per_frame = 1000;
  o.border_px = 20;  // > 21 / 2 + margin_px
  FeatureTracker tracker(o, SensorOptions{});
  std::vector<double> every;
  const auto still = [](int) { return test::translation(-50, -50); };
  const SequenceErrors r = run(&tracker, tex, 20, still, &every);
  ASSERT_GE(r.tracks_from_first, 100u);
  EXPECT_GT(tracker.alignments(), 1000u);
  EXPECT_EQ(tracker.alignmentDrops(), 0u);
  EXPECT_LT(*std::max_element(every.begin(), every.end()), 0.05);
}

// On an exact sub-pixel translation, started at the true position, ECC stays within 0.05 px
// of it: the correction adds no bias of its own where KLT has none.
TEST(TemplateAligner, KeepsTheTruePositionUnderPureTranslation) {
  const test::Texture tex = test::makeTexture(kW + 100, kH + 100, 23);
  const cv::Matx33d H_a = test::translation(-50, -50), H_b = test::translation(-50 + 3.3, -50 - 1.7);
  const cv::Mat a = test::view(tex, H_a, kW, kH), b = test::view(tex, H_b, kW, kH);
  const FrontendOptions o = options(true);
  const TemplateAligner aligner(o.drift_correction);
  const auto corners = GridFastDetector(o).detect(a, {}, 150);
  ASSERT_GE(corners.size(), 100u);
  double worst = 0.0;
  size_t aligned = 0;
  for (const auto& p : corners) {
    // The template footprint plus the search margin must lie inside the image.
    if (p.x < 25 || p.y < 25 || p.x > kW - 26 || p.y > kH - 26) continue;
    ++aligned;
    TrackTemplate t = aligner.capture(a, p);
    const cv::Point2f truth = apply(H_b * H_a.inv(), p);
    const AlignResult r = aligner.align(b, truth, &t);
    ASSERT_TRUE(r.ok) << p;
    EXPECT_GT(r.correlation, 0.95);
    worst = std::max(worst, static_cast<double>(cv::norm(r.px - truth)));
  }
  EXPECT_GE(aligned, 100u);
  EXPECT_LT(worst, 0.05);
}

// ECC failure, a correlation below min_correlation or too large a shift drops the track.
TEST(TemplateAligner, FailsOnAnUnrelatedOrFlatImage) {
  const FrontendOptions o = options(true);
  const TemplateAligner aligner(o.drift_correction);
  const cv::Mat a = test::texture(kW, kH, 24), other = test::texture(kW, kH, 25);
  const cv::Mat flat(kH, kW, CV_8UC1, cv::Scalar(128));
  const cv::Point2f p(200.0f, 150.0f);
  TrackTemplate t = aligner.capture(a, p);
  const cv::Matx23f before = t.warp;
  EXPECT_FALSE(aligner.align(other, p, &t).ok);
  EXPECT_FALSE(aligner.align(flat, p, &t).ok);
  EXPECT_EQ(cv::norm(cv::Mat(t.warp), cv::Mat(before)), 0.0);  // a failure leaves t alone
  EXPECT_TRUE(aligner.align(a, p, &t).ok);
}

// In the tracker: noise that KLT tracks through but that lowers the correlation with the
// template below min_correlation drops every track at its next alignment.
TEST(TemplateAligner, TrackerDropsTracksWhoseCorrelationFallsBelowTheThreshold) {
  const test::Texture tex = test::makeTexture(kW + 100, kH + 100, 26);
  const cv::Mat clean = test::view(tex, test::translation(-50, -50), kW, kH);
  cv::Mat noisy = clean.clone();
  cv::Mat noise(kH, kW, CV_16SC1);
  cv::RNG(7).fill(noise, cv::RNG::NORMAL, 0.0, 25.0);
  cv::Mat sum;
  clean.convertTo(sum, CV_16SC1);
  sum += noise;
  sum.convertTo(noisy, CV_8UC1);
  for (const bool correct : {false, true}) {
    FrontendOptions o = options(correct);
    o.drift_correction.every_frames = 1;
    o.drift_correction.max_per_frame = 1000;
    o.drift_correction.min_correlation = 0.99;
    o.forward_backward_threshold_px = 3.0;  // let KLT keep the noisy points
    o.border_px = 20;                       // every footprint inside the image
    FeatureTracker tracker(o, SensorOptions{});
    const FrameTracks f0 = tracker.track(ImageFrame{0.0, clean}, std::nullopt);
    const FrameTracks f1 = tracker.track(ImageFrame{0.1, noisy}, std::nullopt);
    size_t survivors = 0;
    for (const auto& ob : f1.obs) survivors += ob.track_length == 2;
    if (!correct) {
      EXPECT_GT(survivors, f0.obs.size() / 2);  // KLT alone keeps most of them
    } else {
      EXPECT_EQ(survivors, 0u);
      EXPECT_GT(tracker.alignmentDrops(), f0.obs.size() / 2);
    }
  }
}

TEST(TemplateAligner, ImageScaleChangeIsTheSimilarityScale) {
  std::vector<cv::Point2f> a{{10, 10}, {100, 20}, {50, 80}, {-30, 40}}, b;
  for (const auto& p : a) b.push_back(cv::Point2f(5.0f, -3.0f) + 1.25f * cv::Point2f(-p.y, p.x));
  EXPECT_NEAR(imageScaleChange(a, b), 1.25, 1e-6);
  EXPECT_DOUBLE_EQ(imageScaleChange({{1, 1}, {2, 2}}, {{1, 1}, {4, 4}}), 1.0);  // too few
}

}  // namespace
}  // namespace sirvio

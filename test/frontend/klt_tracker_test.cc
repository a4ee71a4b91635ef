#include "frontend/klt_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "test/support/synthetic_images.h"

namespace sirvio {
namespace {

using test::apply;
using test::median;

constexpr int kW = 640, kH = 480;

// A grid of points well inside the image.
std::vector<cv::Point2f> gridPoints() {
  std::vector<cv::Point2f> pts;
  for (int y = 40; y < kH - 40; y += 40)
    for (int x = 40; x < kW - 40; x += 40) pts.emplace_back(x, y);
  return pts;
}

struct Result {
  double median_error;
  double max_error;
  size_t tracked;
};

// Frame A is the texture under H_a, frame B under H_b; a point p of A sits at
// H_b · H_a⁻¹ · p in B. Both frames are interpolated, so neither is favoured.
Result trackBetween(const cv::Matx33d& H_a, const cv::Matx33d& H_b, uint64_t seed) {
  const test::Texture tex = test::makeTexture(kW + 100, kH + 100, seed);
  const cv::Mat a = test::view(tex, H_a, kW, kH), b = test::view(tex, H_b, kW, kH);
  FrontendOptions options;
  KltTracker klt(options);
  const ImagePyramid pa = klt.buildPyramid(a), pb = klt.buildPyramid(b);
  const auto from = gridPoints();
  std::vector<cv::Point2f> to;
  std::vector<bool> ok;
  klt.track(pa, pb, from, &to, &ok);
  const cv::Matx33d H_ab = H_b * H_a.inv();
  std::vector<double> err;
  for (size_t i = 0; i < from.size(); ++i) {
    if (!ok[i]) continue;
    err.push_back(cv::norm(to[i] - apply(H_ab, from[i])));
  }
  if (err.empty()) return {1e9, 1e9, 0};
  return {median(err), *std::max_element(err.begin(), err.end()), err.size()};
}

using test::translation;

TEST(KltTracker, RecoversSubPixelShift) {
  for (const auto& shift : {cv::Point2d(0.3, -0.2), cv::Point2d(2.7, 1.45), cv::Point2d(-6.6, 9.3)}) {
    const Result r = trackBetween(translation(-30.25, -30.25),
                                  translation(-30.25 + shift.x, -30.25 + shift.y), 11);
    EXPECT_GT(r.tracked, 0.95 * gridPoints().size()) << shift;
    EXPECT_LT(r.median_error, 0.05) << shift;
    EXPECT_LT(r.max_error, 0.3) << shift;
  }
}

TEST(KltTracker, RecoversLargeShiftThroughThePyramid) {
  const Result r = trackBetween(translation(-40, -40), translation(-40 + 25.5, -40 - 18.25), 12);
  EXPECT_GT(r.tracked, 0.9 * gridPoints().size());
  EXPECT_LT(r.median_error, 0.1);
}

TEST(KltTracker, RecoversHomography) {
  // Zoom by 1.5 %, rotate by 1°, shift and tilt slightly about the image centre: the kind of
  // motion a descending camera sees between two frames.
  const double c = std::cos(M_PI / 180.0) * 1.015, s = std::sin(M_PI / 180.0) * 1.015;
  const cv::Matx33d to_centre = translation(-kW / 2.0, -kH / 2.0);
  const cv::Matx33d back = translation(kW / 2.0 + 1.3, kH / 2.0 - 0.7);
  const cv::Matx33d motion(c, -s, 0, s, c, 0, 2e-6, -1e-6, 1);
  const cv::Matx33d H_a = translation(-30.5, -30.5);
  const Result r = trackBetween(H_a, back * motion * to_centre * H_a, 13);
  EXPECT_GT(r.tracked, 0.9 * gridPoints().size());
  EXPECT_LT(r.median_error, 0.1);
  EXPECT_LT(r.max_error, 0.5);
}

TEST(KltTracker, ForwardBackwardCheckDropsPointsOnAChangedImage) {
  // The second image is unrelated texture: almost nothing may pass the round trip.
  FrontendOptions options;
  KltTracker klt(options);
  const ImagePyramid pa = klt.buildPyramid(test::texture(kW, kH, 1));
  const ImagePyramid pb = klt.buildPyramid(test::texture(kW, kH, 2));
  const auto from = gridPoints();
  std::vector<cv::Point2f> to;
  std::vector<bool> ok;
  klt.track(pa, pb, from, &to, &ok);
  EXPECT_LT(std::count(ok.begin(), ok.end(), true), static_cast<long>(0.1 * from.size()));
}

TEST(KltTracker, DropsPointsLeavingTheImage) {
  FrontendOptions options;
  KltTracker klt(options);
  const test::Texture tex = test::makeTexture(kW + 100, kH + 100, 3);
  const ImagePyramid pa = klt.buildPyramid(test::view(tex, translation(-50, -50), kW, kH));
  const ImagePyramid pb = klt.buildPyramid(test::view(tex, translation(-50 + 8, -50), kW, kH));
  // Points near the right edge move by +8 px out of the border.
  const std::vector<cv::Point2f> from = {{kW - 15.0f, 200.0f}, {300.0f, 200.0f}};
  std::vector<cv::Point2f> to;
  std::vector<bool> ok;
  klt.track(pa, pb, from, &to, &ok);
  EXPECT_FALSE(ok[0]);
  EXPECT_TRUE(ok[1]);
}

TEST(KltTracker, EmptyInputGivesEmptyOutput) {
  FrontendOptions options;
  KltTracker klt(options);
  const ImagePyramid p = klt.buildPyramid(test::texture(64, 64, 4));
  std::vector<cv::Point2f> to = {{1, 1}};
  std::vector<bool> ok;
  klt.track(p, p, {}, &to, &ok);
  EXPECT_TRUE(to.empty());
  EXPECT_TRUE(ok.empty());
}

}  // namespace
}  // namespace sirvio

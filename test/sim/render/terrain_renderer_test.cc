#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/error.h"
#include "core/sensor_options.h"
#include "sim/render/terrain_renderer.h"
#include "sim/terrain/canyon_terrain.h"
#include "sim/terrain/flat_terrain.h"
#include "sim/terrain/terrain_factory.h"
#include "test/support/sim_test_scenes.h"

namespace sirvio::sim {
namespace {

using testing::nadir;
using testing::defaultCanyon;

const PinholeCamera& defaultCamera() {
  static const PinholeCamera camera = CameraOptions{}.camera();
  return camera;
}

// A spot on level ground of the default canyon (plateau), for the low-altitude frames.
const Eigen::Vector2d kLevelSpot(-20000.0, 25000.0);

struct ImageStats {
  double mean, stddev, dark, saturated;  // dark/saturated: fraction of 0 and 255 pixels
  size_t fast;
};
ImageStats stats(const cv::Mat& image) {
  cv::Scalar mean, sd;
  cv::meanStdDev(image, mean, sd);
  const double n = image.total();
  std::vector<cv::KeyPoint> corners;
  cv::FAST(image, corners, 20, true);
  return {mean[0], sd[0], cv::countNonZero(image == 0) / n, cv::countNonZero(image == 255) / n,
          corners.size()};
}

TEST(TerrainRenderer, FlatTerrainImageShiftMatchesTheOpticalFlow) {
  const auto flat = std::make_shared<FlatTerrain>(0.0, 20000.0);
  const TerrainRenderer renderer(flat, RenderOptions{});
  const PinholeCamera& camera = defaultCamera();
  const double altitude = 400.0;
  const cv::Mat a = renderer.render(camera, nadir(Eigen::Vector3d(10.0, 20.0, altitude)));
  // Translating the camera by (dx, dy) moves the ground by -fx·dx/h in u and +fy·dy/h in v
  // (C's y axis is W's −y).
  const double dx = 2.7, dy = -1.9;
  const cv::Mat b =
      renderer.render(camera, nadir(Eigen::Vector3d(10.0 + dx, 20.0 + dy, altitude)));
  cv::Mat fa, fb, window;
  a.convertTo(fa, CV_64F);
  b.convertTo(fb, CV_64F);
  cv::createHanningWindow(window, a.size(), CV_64F);
  const cv::Point2d shift = cv::phaseCorrelate(fa, fb, window);
  EXPECT_NEAR(shift.x, -camera.fx() * dx / altitude, 0.2);
  EXPECT_NEAR(shift.y, camera.fy() * dy / altitude, 0.2);
}

TEST(TerrainRenderer, CanyonImagesHaveContrastAndCornersAtBothEndsOfTheDescent) {
  const auto terrain = defaultCanyon();
  const TerrainRenderer renderer(terrain, RenderOptions{});
  const double x = kLevelSpot.x(), y = kLevelSpot.y();
  for (const double altitude : {12000.0, 200.0}) {
    const cv::Mat image =
        renderer.render(defaultCamera(), nadir(Eigen::Vector3d(x, y, terrain->height(x, y) + altitude)));
    ASSERT_EQ(image.type(), CV_8UC1);
    ASSERT_EQ(image.cols, 640);
    ASSERT_EQ(image.rows, 480);
    const ImageStats s = stats(image);
    SCOPED_TRACE("altitude " + std::to_string(altitude));
    EXPECT_GT(s.mean, 50.0);
    EXPECT_LT(s.mean, 200.0);
    EXPECT_GT(s.stddev, 15.0);
    EXPECT_LT(s.dark, 0.01);
    EXPECT_LT(s.saturated, 0.01);
    EXPECT_GE(s.fast, 150u);
  }
}

// KLT follows the texture between consecutive 10 Hz frames of a descent (v = [12, -9, -56]
// m/s) at both ends, and goes where the geometry says: the tracked position matches the
// projection of the first frame's terrain point into the second frame.
TEST(TerrainRenderer, KltTracksMatchTheGeometryAtBothEndsOfTheDescent) {
  const auto terrain = defaultCanyon();
  const TerrainRenderer renderer(terrain, RenderOptions{});
  const PinholeCamera& camera = defaultCamera();
  const Eigen::Vector3d step(1.2, -0.9, -5.6);  // one frame at 10 Hz
  const double x = 15000.0, y = -3000.0;
  for (const double altitude : {12000.0, 200.0}) {
    SCOPED_TRACE("altitude " + std::to_string(altitude));
    const Eigen::Isometry3d Ta = nadir(Eigen::Vector3d(x, y, terrain->height(x, y) + altitude));
    Eigen::Isometry3d Tb = Ta;
    Tb.translation() += step;
    const cv::Mat a = renderer.render(camera, Ta), b = renderer.render(camera, Tb);
    std::vector<cv::Point2f> pa, pb;
    cv::goodFeaturesToTrack(a, pa, 300, 0.01, 10.0);
    ASSERT_GT(pa.size(), 150u);
    std::vector<unsigned char> ok;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(a, b, pa, pb, ok, err, cv::Size(21, 21), 3);
    int tracked = 0, agree = 0;
    std::vector<double> errors;
    for (size_t i = 0; i < pa.size(); ++i) {
      if (!ok[i]) continue;
      ++tracked;
      const auto hit = renderer.pixelHit(camera, Ta, Eigen::Vector2d(pa[i].x, pa[i].y));
      ASSERT_TRUE(hit);
      Eigen::Vector2d uv;
      ASSERT_TRUE(camera.project(Tb.inverse() * hit->point, &uv));
      const double e = (uv - Eigen::Vector2d(pb[i].x, pb[i].y)).norm();
      errors.push_back(e);
      agree += e < 1.0;
    }
    EXPECT_GT(tracked, 0.9 * pa.size());
    EXPECT_GT(agree, 0.9 * tracked);
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    EXPECT_LT(errors[errors.size() / 2], 0.2);
  }
}

TEST(TerrainRenderer, PixelTerrainPointProjectsBackToThePixel) {
  const auto terrain = defaultCanyon();
  const TerrainRenderer renderer(terrain, RenderOptions{});
  const PinholeCamera& camera = defaultCamera();
  // An oblique view across the canyon so that walls and far ground are in the picture.
  Eigen::Isometry3d T_WC = nadir(Eigen::Vector3d(0.0, -15000.0, 9000.0));
  T_WC.linear() = T_WC.linear() * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix();
  cv::Mat depth;
  const cv::Mat image = renderer.render(camera, T_WC, &depth);
  int checked = 0, hit_agrees = 0, sampled = 0;
  std::vector<double> height_error, depth_error;
  for (int v = 2; v < camera.height(); v += 7)
    for (int u = 3; u < camera.width(); u += 9) {
      ++sampled;
      const auto hit = renderer.pixelHit(camera, T_WC, Eigen::Vector2d(u, v));
      const double d = depth.at<double>(v, u);
      hit_agrees += static_cast<bool>(hit) == (d > 0.0);
      if (!hit || !(d > 0.0)) continue;
      Eigen::Vector2d uv;
      ASSERT_TRUE(camera.project(T_WC.inverse() * hit->point, &uv));
      EXPECT_NEAR(uv.x(), u, 1e-6);
      EXPECT_NEAR(uv.y(), v, 1e-6);
      // The rendered point lies on the pixel's ray at the mesh depth; it must sit on the
      // surface the ray caster resolves, within a fraction of the pixel's footprint.
      const Eigen::Vector3d b_C = camera.unproject(Eigen::Vector2d(u, v));
      const double footprint = d / (camera.fx() * b_C.squaredNorm());
      const Eigen::Vector3d q = T_WC * (d * b_C.normalized());
      height_error.push_back(std::fabs(q.z() - terrain->surfaceAtScale(q.x(), q.y(), footprint).height) /
                             footprint);
      depth_error.push_back(std::fabs(d - hit->distance) / hit->distance);
      ++checked;
    }
  ASSERT_GT(checked, 2000);
  EXPECT_GT(hit_agrees, 0.995 * sampled);
  auto quantile = [](std::vector<double> x, double q) {
    std::nth_element(x.begin(), x.begin() + static_cast<size_t>(q * (x.size() - 1)), x.end());
    return x[static_cast<size_t>(q * (x.size() - 1))];
  };
  // Away from occlusion edges (a pixel either side of a wall's rim may see the other
  // surface) the mesh is the ray caster's surface to within a tenth of a footprint.
  EXPECT_LT(quantile(height_error, 0.5), 0.05);
  EXPECT_LT(quantile(height_error, 0.95), 0.3);
  EXPECT_LT(quantile(depth_error, 0.95), 1e-3);
  std::printf("height error / footprint: median %.3f, 95%% %.3f, 99%% %.3f; depth 95%% %.2e\n",
              quantile(height_error, 0.5), quantile(height_error, 0.95),
              quantile(height_error, 0.99), quantile(depth_error, 0.95));
}

TEST(TerrainRenderer, SameInputsSameBytesForAnyThreadCount) {
  TerrainOptions o;
  o.size_m = 16000.0;
  o.canyon_floor_half_width_m = 1500.0;
  o.canyon_wall_width_m = 2000.0;
  const auto terrain = makeTerrain(o);
  RenderOptions one, two;
  two.threads = 2;
  const Eigen::Isometry3d T = nadir(Eigen::Vector3d(300.0, -200.0, 3000.0));
  const PinholeCamera camera = PinholeCamera::fromHorizontalFov(320, 240, M_PI / 2);
  const cv::Mat a = TerrainRenderer(terrain, one).render(camera, T);
  const cv::Mat b = TerrainRenderer(terrain, two).render(camera, T);
  const cv::Mat c = TerrainRenderer(makeTerrain(o), one).render(camera, T);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a, c, cv::NORM_INF), 0.0);
  // Another terrain seed is another terrain; another albedo seed another texture.
  o.seed = 99;
  const cv::Mat d = TerrainRenderer(makeTerrain(o), one).render(camera, T);
  EXPECT_GT(cv::norm(a, d, cv::NORM_L1) / a.total(), 2.0);
  RenderOptions other = one;
  other.albedo.seed = 5;
  const cv::Mat e = TerrainRenderer(terrain, other).render(camera, T);
  EXPECT_GT(cv::norm(a, e, cv::NORM_L1) / a.total(), 2.0);
}

TEST(TerrainRenderer, ShadingFollowsTheSun) {
  // A plane tilted towards the sun is brighter than one tilted away (Lambert).
  TerrainOptions o;
  o.type = "tilted";
  o.tilt_slope_deg = 20.0;
  RenderOptions r;
  r.sun_azimuth_deg = 0.0;
  r.sun_elevation_deg = 40.0;
  const Eigen::Isometry3d T = nadir(Eigen::Vector3d(0.0, 0.0, 2000.0));
  o.tilt_azimuth_deg = 180.0;  // rises towards -x: faces +x, the sun
  const double towards = cv::mean(TerrainRenderer(makeTerrain(o), r).render(defaultCamera(), T))[0];
  o.tilt_azimuth_deg = 0.0;
  const double away = cv::mean(TerrainRenderer(makeTerrain(o), r).render(defaultCamera(), T))[0];
  // The sun is 50° from the zenith: 30° from the normal tilted towards it, 70° from the other.
  const double n_sun_towards = std::cos(30.0 * M_PI / 180.0);
  const double n_sun_away = std::cos(70.0 * M_PI / 180.0);
  // Mean radiance ∝ ambient + (1 − ambient)·n·s / sin(elevation); the albedo mean cancels.
  const double s = std::sin(40.0 * M_PI / 180.0);
  const double expected = (r.ambient + (1 - r.ambient) * n_sun_towards / s) /
                          (r.ambient + (1 - r.ambient) * n_sun_away / s);
  EXPECT_NEAR(towards / away, expected, 0.03 * expected);
}

TEST(TerrainRenderer, RejectsBadOptions) {
  const auto flat = std::make_shared<FlatTerrain>(0.0, 1000.0);
  RenderOptions r;
  r.sun_elevation_deg = 0.0;
  EXPECT_THROW(TerrainRenderer(flat, r), Error);
  r = RenderOptions{};
  r.threads = 0;
  EXPECT_THROW(TerrainRenderer(flat, r), Error);
  EXPECT_THROW(TerrainRenderer(nullptr, RenderOptions{}), Error);
}

}  // namespace
}  // namespace sirvio::sim

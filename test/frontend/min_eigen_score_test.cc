#include "frontend/min_eigen_score.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "test/support/synthetic_images.h"

namespace sirvio {
namespace {

// I = 60 + 2 dx² + dy² + 3 dx − 2 dy around (20, 15): the Sobel/8 derivatives of a quadratic
// are exact, Ix = 4 dx + 3 and Iy = 2 dy − 2, so G over the 9×9 window is, by hand,
//   Σ Ix² = 9 Σ (4dx+3)² = 9 (16·60 + 9·9) = 9369
//   Σ Iy² = 9 Σ (2dy−2)² = 9 (4·60 + 4·9) = 2484
//   Σ IxIy = Σ(4dx+3) · Σ(2dy−2) = 27 · (−18) = −486
// (Σ dx² over −4..4 is 60).
cv::Mat quadraticPatch() {
  cv::Mat img(30, 40, CV_8UC1);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const int dx = x - 20, dy = y - 15;
      img.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(60 + 2 * dx * dx + dy * dy + 3 * dx - 2 * dy);
    }
  return img;
}

TEST(MinEigenScore, MatchesHandComputedGradientMatrix) {
  const cv::Mat img = quadraticPatch();
  Eigen::Matrix2d G;
  ASSERT_TRUE(spatialGradientMatrix(img, Eigen::Vector2d(20, 15), 9, &G));
  EXPECT_DOUBLE_EQ(G(0, 0), 9369.0);
  EXPECT_DOUBLE_EQ(G(1, 1), 2484.0);
  EXPECT_DOUBLE_EQ(G(0, 1), -486.0);
  EXPECT_DOUBLE_EQ(G(1, 0), -486.0);
  const double lambda_min =
      0.5 * (9369.0 + 2484.0) - std::sqrt(0.25 * (9369.0 - 2484.0) * (9369.0 - 2484.0) + 486.0 * 486.0);
  EXPECT_NEAR(minEigenScore(img, Eigen::Vector2d(20, 15), 9), lambda_min, 1e-9);
  // The nearest pixel is used.
  EXPECT_NEAR(minEigenScore(img, Eigen::Vector2d(20.4, 14.6), 9), lambda_min, 1e-9);
}

TEST(MinEigenScore, EdgeHasZeroScore) {
  // A pure ramp has rank-1 G: no corner.
  cv::Mat img(30, 30, CV_8UC1);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 30; ++x) img.at<uint8_t>(y, x) = static_cast<uint8_t>(50 + 3 * x + 2 * y);
  EXPECT_NEAR(minEigenScore(img, Eigen::Vector2d(15, 15), 9), 0.0, 1e-9);
  Eigen::Matrix2d G;
  ASSERT_TRUE(spatialGradientMatrix(img, Eigen::Vector2d(15, 15), 9, &G));
  EXPECT_DOUBLE_EQ(G(0, 0), 81.0 * 9.0);
  EXPECT_DOUBLE_EQ(G(1, 1), 81.0 * 4.0);
}

TEST(MinEigenScore, AgreesWithCornerMinEigenVal) {
  const cv::Mat img = test::texture(120, 100, 5);
  for (int w : {3, 5, 9, 11}) {
    cv::Mat cv_score;
    cv::cornerMinEigenVal(img, cv_score, w, 3);
    for (int y = 20; y < 80; y += 7)
      for (int x = 20; x < 100; x += 9) {
        // cornerMinEigenVal scales each Sobel derivative by 1/(4·w·255); ours by 1/8.
        const double expected = cv_score.at<float>(y, x) * (255.0 * w) * (255.0 * w) / 4.0;
        const double ours = minEigenScore(img, Eigen::Vector2d(x, y), w);
        EXPECT_NEAR(ours, expected, 1e-4 * expected + 1e-6) << "w " << w << " at " << x << "," << y;
      }
  }
}

TEST(MinEigenScore, NanWhenWindowLeavesTheImage) {
  const cv::Mat img = test::texture(40, 30, 1);
  EXPECT_TRUE(std::isnan(minEigenScore(img, Eigen::Vector2d(4, 15), 9)));   // needs x >= 5
  EXPECT_FALSE(std::isnan(minEigenScore(img, Eigen::Vector2d(5, 15), 9)));
  EXPECT_TRUE(std::isnan(minEigenScore(img, Eigen::Vector2d(35, 15), 9)));  // needs x <= 34
  EXPECT_FALSE(std::isnan(minEigenScore(img, Eigen::Vector2d(34, 24), 9)));
  EXPECT_TRUE(std::isnan(minEigenScore(img, Eigen::Vector2d(NAN, 15), 9)));
}

TEST(MinEigenScore, BadInputIsAnError) {
  EXPECT_THROW(minEigenScore(cv::Mat(), Eigen::Vector2d(5, 5), 9), Error);
  EXPECT_THROW(minEigenScore(cv::Mat(30, 30, CV_8UC3, cv::Scalar(0)), Eigen::Vector2d(15, 15), 9),
               Error);
  EXPECT_THROW(minEigenScore(cv::Mat(30, 30, CV_8UC1, cv::Scalar(0)), Eigen::Vector2d(15, 15), 8),
               Error);
}

}  // namespace
}  // namespace sirvio

#include "sim/sensors/image_noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "core/error.h"

namespace sirvio::sim {
namespace {

double noiseSd(double sigma, uint64_t seed) {
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(128));
  ImageNoise(sigma, seed).apply(image, 0);
  cv::Scalar mean, sd;
  cv::meanStdDev(image, mean, sd);
  EXPECT_NEAR(mean[0], 128.0, 0.02);
  return sd[0];
}

TEST(ImageNoise, StandardDeviationIsTheConfiguredSigmaAfterRounding) {
  for (double sigma : {1.0, 2.0, 5.0}) EXPECT_NEAR(noiseSd(sigma, 3), sigma, 0.03 * sigma);
}

TEST(ImageNoise, ZeroSigmaLeavesTheImageAlone) {
  cv::Mat image(48, 64, CV_8UC1, cv::Scalar(17));
  ImageNoise(0.0, 1).apply(image, 3);
  EXPECT_EQ(cv::countNonZero(image != 17), 0);
}

TEST(ImageNoise, SaturatesInsteadOfWrapping) {
  cv::Mat white(100, 100, CV_8UC1, cv::Scalar(255)), black(100, 100, CV_8UC1, cv::Scalar(0));
  ImageNoise noise(3.0, 5);
  noise.apply(white, 0);
  noise.apply(black, 0);
  double lo, hi;
  cv::minMaxLoc(white, &lo, &hi);
  EXPECT_GT(lo, 230.0);
  cv::minMaxLoc(black, &lo, &hi);
  EXPECT_LT(hi, 25.0);
}

TEST(ImageNoise, SameSeedAndFrameSameBytesOtherwiseDifferent) {
  const cv::Mat base(60, 80, CV_8UC1, cv::Scalar(100));
  const auto noisy = [&](uint64_t seed, uint64_t frame) {
    cv::Mat m = base.clone();
    ImageNoise(1.0, seed).apply(m, frame);
    return m;
  };
  EXPECT_EQ(cv::countNonZero(noisy(1, 4) != noisy(1, 4)), 0);
  EXPECT_GT(cv::countNonZero(noisy(1, 4) != noisy(1, 5)), 100);
  EXPECT_GT(cv::countNonZero(noisy(1, 4) != noisy(2, 4)), 100);
}

TEST(ImageNoise, RejectsANonGreyImage) {
  cv::Mat colour(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
  EXPECT_THROW(ImageNoise(1.0, 1).apply(colour, 0), Error);
}

}  // namespace
}  // namespace sirvio::sim

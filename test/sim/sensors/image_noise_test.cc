#include "sim/sensors/image_noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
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

// Pearson's χ² of the noise k = pixel − 128 on a mid-grey frame against the rounded Gaussian
// P(k) = Φ((k+½−shift)/s) − Φ((k−½−shift)/s); bins with fewer than 20 expected counts are
// pooled into the two end bins. `bins` returns the number of bins used.
double chiSquare(const cv::Mat& noisy, double s, double shift, int* bins) {
  std::map<int, double> observed;
  for (int r = 0; r < noisy.rows; ++r)
    for (int c = 0; c < noisy.cols; ++c) observed[noisy.at<uint8_t>(r, c) - 128] += 1.0;
  const double n = static_cast<double>(noisy.total());
  const auto cdf = [&](double x) { return 0.5 * std::erfc(-(x - shift) / (s * std::sqrt(2.0))); };
  int k_lo = 0, k_hi = 0;
  while (n * cdf(k_lo - 1.5) >= 20.0) --k_lo;          // P(k ≤ k_lo − 1) still large enough
  while (n * (1.0 - cdf(k_hi + 1.5)) >= 20.0) ++k_hi;  // P(k ≥ k_hi + 1) likewise
  double chi2 = 0.0;
  *bins = 0;
  for (int k = k_lo; k <= k_hi; ++k) {
    const double lo = k == k_lo ? 0.0 : cdf(k - 0.5), hi = k == k_hi ? 1.0 : cdf(k + 0.5);
    double o = 0.0;
    for (const auto& [value, count] : observed)
      if ((value == k) || (k == k_lo && value < k) || (k == k_hi && value > k)) o += count;
    const double e = n * (hi - lo);
    chi2 += (o - e) * (o - e) / e;
    ++*bins;
  }
  return chi2;
}

TEST(ImageNoise, NoiseFollowsTheRoundedGaussian) {
  // Above the 99.99 % quantile of χ² for up to 20 degrees of freedom (49.6): a correct
  // sampler fails one seed in 10⁴ or fewer.
  constexpr double kThreshold = 50.0;
  for (double sigma : {1.0, 2.5}) {
    cv::Mat image(480, 640, CV_8UC1, cv::Scalar(128));
    const ImageNoise noise(sigma, 11);
    noise.apply(image, 2);
    const double s = std::sqrt(sigma * sigma - 1.0 / 12.0);
    EXPECT_DOUBLE_EQ(noise.drawSigma(), s);
    int bins = 0;
    EXPECT_LT(chiSquare(image, s, 0.0, &bins), kThreshold) << "sigma " << sigma;
    EXPECT_GE(bins, 7);
    EXPECT_LE(bins, 21);
  }
  // The test's power, on 307200 pixels at σ = 1: the unnarrowed σ (4 % wide), a σ' 2 % off
  // and a draw rounded half a level off all give χ² far above the threshold.
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(128));
  ImageNoise(1.0, 11).apply(image, 2);
  const double s = std::sqrt(1.0 - 1.0 / 12.0);
  int bins = 0;
  EXPECT_GT(chiSquare(image, 1.0, 0.0, &bins), 2.0 * kThreshold) << "unnarrowed σ";
  EXPECT_GT(chiSquare(image, 1.02 * s, 0.0, &bins), kThreshold) << "σ' 2 % wide";
  EXPECT_GT(chiSquare(image, 0.98 * s, 0.0, &bins), kThreshold) << "σ' 2 % narrow";
  EXPECT_GT(chiSquare(image, s, 0.5, &bins), 2.0 * kThreshold) << "floor instead of round";
}

// Lag-1 correlation of the noise along rows and down columns.
TEST(ImageNoise, NeighbouringPixelsAreUncorrelated) {
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(128));
  ImageNoise(1.0, 13).apply(image, 5);
  cv::Mat k;
  image.convertTo(k, CV_64F, 1.0, -128.0);
  const auto correlation = [](const cv::Mat& a, const cv::Mat& b) {
    cv::Scalar ma, sa, mb, sb;
    cv::meanStdDev(a, ma, sa);
    cv::meanStdDev(b, mb, sb);
    return (cv::mean(a.mul(b))[0] - ma[0] * mb[0]) / (sa[0] * sb[0]);
  };
  const cv::Mat left = k.colRange(0, k.cols - 1), right = k.colRange(1, k.cols);
  const cv::Mat up = k.rowRange(0, k.rows - 1), down = k.rowRange(1, k.rows);
  const double bound = 4.0 / std::sqrt(static_cast<double>(left.total()));
  EXPECT_LT(std::abs(correlation(left.clone(), right.clone())), bound);
  EXPECT_LT(std::abs(correlation(up.clone(), down.clone())), bound);
  // The same pixel in consecutive frames is uncorrelated too.
  cv::Mat next(480, 640, CV_8UC1, cv::Scalar(128)), k_next;
  ImageNoise(1.0, 13).apply(next, 6);
  next.convertTo(k_next, CV_64F, 1.0, -128.0);
  EXPECT_LT(std::abs(correlation(k, k_next)), 4.0 / std::sqrt(static_cast<double>(k.total())));
}

TEST(ImageNoise, RejectsANonGreyImage) {
  cv::Mat colour(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
  EXPECT_THROW(ImageNoise(1.0, 1).apply(colour, 0), Error);
}

}  // namespace
}  // namespace sirvio::sim

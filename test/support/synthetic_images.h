#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdint>
#include <vector>

// Textured test images with an exactly known motion.
//
// The texture is a sum of blurred noise octaves (seeded cv::RNG) with amplitude growing with
// scale, like natural images, so that every pyramid level keeps contrast. It is stored
// `oversample` times finer than the image; a view is the texture warped at that fine
// resolution and then area-averaged down (cv::INTER_AREA), which models a camera that
// integrates light over each pixel and keeps interpolation error far below the tracker's.
namespace sirvio::test {

struct Texture {
  cv::Mat fine;        // CV_32FC1, oversample × the size in image pixels
  int oversample = 4;
};

inline Texture makeTexture(int width, int height, uint64_t seed, int oversample = 4) {
  cv::RNG rng(seed);
  cv::Mat sum = cv::Mat::zeros(height, width, CV_32FC1);
  double amplitude = 1.0;
  for (double sigma : {1.2, 2.5, 5.0, 10.0, 20.0}) {
    cv::Mat noise(height, width, CV_32FC1), smooth;
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
    cv::GaussianBlur(noise, smooth, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
    cv::Scalar mean, stddev;
    cv::meanStdDev(smooth, mean, stddev);
    sum += smooth * (amplitude / stddev[0]);
    amplitude *= 1.4;
  }
  cv::normalize(sum, sum, 20.0, 235.0, cv::NORM_MINMAX);
  Texture t;
  t.oversample = oversample;
  cv::resize(sum, t.fine, cv::Size(), oversample, oversample, cv::INTER_CUBIC);
  return t;
}

// The view under H, which maps texture coordinates (in image pixels, pixel centres at
// integers) to image pixels: the image point p shows the texture point H⁻¹ p.
inline cv::Mat view(const Texture& tex, const cv::Matx33d& H, int width, int height) {
  const double f = tex.oversample, c = 0.5 * (f - 1.0);
  // Fine-grid coordinates of an image-pixel coordinate p: f p + (f − 1)/2, so that area
  // averaging of f×f fine pixels lands on the pixel centre.
  const cv::Matx33d S(f, 0, c, 0, f, c, 0, 0, 1);
  const cv::Matx33d H_fine = S * H * S.inv();
  cv::Mat fine, coarse, out;
  cv::warpPerspective(tex.fine, fine, cv::Mat(H_fine), cv::Size(width * tex.oversample,
                      height * tex.oversample), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  cv::resize(fine, coarse, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  coarse.convertTo(out, CV_8UC1);
  return out;
}

inline cv::Matx33d translation(double x, double y) { return {1, 0, x, 0, 1, y, 0, 0, 1}; }

// A plain 8-bit texture image (no motion), for tests that need only an image.
inline cv::Mat texture(int width, int height, uint64_t seed) {
  return view(makeTexture(width, height, seed, 1), cv::Matx33d::eye(), width, height);
}

// Where the homography H takes pixel p.
template <class Point>
Point apply(const cv::Matx33d& H, const Point& p) {
  const cv::Vec3d q = H * cv::Vec3d(p.x, p.y, 1.0);
  return Point(static_cast<decltype(p.x)>(q[0] / q[2]), static_cast<decltype(p.y)>(q[1] / q[2]));
}

inline double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace sirvio::test

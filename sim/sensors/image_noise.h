#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>

// Additive Gaussian intensity noise on 8-bit images (the paper's 1σ image noise), from its
// own seeded generator. Images are rounded and saturated back to [0, 255]; away from
// saturation the added noise has standard deviation σ, rounding included.
namespace sirvio::sim {

class ImageNoise {
 public:
  ImageNoise(double sigma, uint64_t seed) : sigma_(sigma), seed_(seed) {}

  double sigma() const { return sigma_; }

  // Adds noise to a CV_8UC1 image in place. The draws depend only on the seed and on
  // `frame_index`, so frames can be noised in any order or on any thread with the same bytes.
  void apply(cv::Mat& image, uint64_t frame_index) const;

 private:
  double sigma_;
  uint64_t seed_;
};

}  // namespace sirvio::sim

#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

// Additive Gaussian intensity noise on 8-bit images (the paper's 1σ image noise), from its
// own seeded generator. Images are rounded and saturated back to [0, 255]; away from
// saturation the added noise has standard deviation σ, rounding included.
//
// A grey level v is an integer, so round(v + σ'n) = v + round(σ'n) (ties have probability
// zero): the noise added to a pixel is an integer k with the rounded-Gaussian law
// P(k) = Φ((k+½)/σ') − Φ((k−½)/σ'). k is drawn exactly from that law by inverse CDF over a
// 64-bit uniform, with a guide table (Chen and Asau 1974) to start the search near the answer.
namespace sirvio::sim {

class ImageNoise {
 public:
  ImageNoise(double sigma, uint64_t seed);

  double sigma() const { return sigma_; }

  // The σ' of the Gaussian before rounding: narrowed so that σ is delivered after rounding.
  double drawSigma() const { return draw_sigma_; }

  // Adds noise to a CV_8UC1 image in place. The draws depend only on the seed and on
  // `frame_index`, so frames can be noised in any order or on any thread with the same bytes.
  void apply(cv::Mat& image, uint64_t frame_index) const;

 private:
  double sigma_;
  double draw_sigma_ = 0.0;
  uint64_t seed_;
  int k_max_ = 0;                   // k ∈ [−k_max_, k_max_]; the tails are folded in
  std::vector<uint64_t> cdf_;       // cdf_[j]: 2⁶⁴·P(k ≤ j − k_max_), for j < 2·k_max_
  std::vector<uint32_t> guide_;     // guide_[g]: the bin of the smallest u in cell g
  int guide_shift_ = 64;            // cell of u: u >> guide_shift_
};

}  // namespace sirvio::sim

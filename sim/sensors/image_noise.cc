#include "sim/sensors/image_noise.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "sim/sensors/simulation_seeds.h"

namespace sirvio::sim {
namespace {

// SplitMix64's increment (Steele, Lea, Flood 2014): pixel i of a frame takes the generator's
// i-th output, mixSeed(state + i·γ), so the draws need no loop-carried state.
constexpr uint64_t kGamma = 0x9E3779B97F4A7C15ull;

// 2⁶⁴·p, truncated, for a tail probability 0 ≤ p ≤ ½ (53 bits of p kept).
uint64_t scaled(double p) { return static_cast<uint64_t>(std::ldexp(p, 64)); }

}  // namespace

ImageNoise::ImageNoise(double sigma, uint64_t seed) : sigma_(sigma), seed_(seed) {
  if (!(sigma_ > 0.0)) return;
  // Rounding to whole grey levels adds variance 1/12 (Sheppard's correction, accurate for
  // σ of half a level and more), so the draw is narrowed to deliver σ in the 8-bit image.
  const double var = sigma_ * sigma_;
  draw_sigma_ = var > 1.0 / 6.0 ? std::sqrt(var - 1.0 / 12.0) : sigma_;
  // Beyond |k| = k_max_ the tails hold 2·Φc((k_max_+½)/σ') ≤ 2·Φc(8) = 1.2e-15 of the
  // probability; they are folded into the end bins k = ±k_max_.
  k_max_ = std::max(1, static_cast<int>(std::ceil(8.0 * draw_sigma_)));
  if (k_max_ > 255) k_max_ = 255;  // a larger |k| saturates every grey level anyway
  const int bins = 2 * k_max_ + 1;
  const double inv = 1.0 / (draw_sigma_ * std::sqrt(2.0));
  // Each threshold from its own tail, P(k ≤ m) = ½erfc(−(m+½)/(σ'√2)) below the centre and
  // 1 − P(k ≥ m+1) above it, so neither loses digits to 1 − p; 2⁶⁴ − x wraps to the threshold.
  // An upper tail that underflows (σ' of a hundredth) becomes the largest u, unreachable
  // but for probability 2⁻⁶⁴.
  cdf_.resize(bins - 1);
  for (int j = 0; j + 1 < bins; ++j) {
    const int m = j - k_max_;
    if (m < 0) {
      cdf_[j] = scaled(0.5 * std::erfc(-(m + 0.5) * inv));
    } else {
      const uint64_t upper = scaled(0.5 * std::erfc((m + 0.5) * inv));
      cdf_[j] = upper == 0 ? ~uint64_t{0} : 0 - upper;
    }
  }
  // About two guide cells per bin keeps the search to one or two comparisons.
  int guide_bits = 8;
  while ((1 << guide_bits) < 2 * bins) ++guide_bits;
  guide_shift_ = 64 - guide_bits;
  guide_.resize(size_t{1} << guide_bits);
  uint32_t j = 0;
  for (size_t g = 0; g < guide_.size(); ++g) {
    const uint64_t u0 = static_cast<uint64_t>(g) << guide_shift_;
    while (j < cdf_.size() && cdf_[j] <= u0) ++j;
    guide_[g] = j;
  }
}

void ImageNoise::apply(cv::Mat& image, uint64_t frame_index) const {
  if (image.type() != CV_8UC1) throw Error("image noise: expected an 8-bit grey image");
  if (!(sigma_ > 0.0)) return;
  const uint64_t state = deriveSeed(seed_, "image.noise", frame_index);
  const uint64_t* cdf = cdf_.data();
  const uint32_t last = static_cast<uint32_t>(cdf_.size());
  uint64_t pixel = 0;
  for (int r = 0; r < image.rows; ++r) {
    uint8_t* row = image.ptr<uint8_t>(r);
    for (int c = 0; c < image.cols; ++c, ++pixel) {
      const uint64_t u = mixSeed(state + pixel * kGamma);
      uint32_t j = guide_[u >> guide_shift_];
      while (j < last && u >= cdf[j]) ++j;  // bin j: cdf[j−1] ≤ u < cdf[j]
      const int v = row[c] + static_cast<int>(j) - k_max_;
      row[c] = static_cast<uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
    }
  }
}

}  // namespace sirvio::sim

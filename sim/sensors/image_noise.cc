#include "sim/sensors/image_noise.h"

#include <cmath>

#include "core/error.h"
#include "sim/sensors/simulation_seeds.h"

namespace sirvio::sim {

void ImageNoise::apply(cv::Mat& image, uint64_t frame_index) const {
  if (image.type() != CV_8UC1) throw Error("image noise: expected an 8-bit grey image");
  if (sigma_ <= 0.0) return;
  // Rounding to whole grey levels adds variance 1/12 (Sheppard's correction, accurate for
  // σ of half a level and more), so the draw is narrowed to deliver σ in the 8-bit image.
  const double var = sigma_ * sigma_;
  const double sigma = var > 1.0 / 6.0 ? std::sqrt(var - 1.0 / 12.0) : sigma_;
  GaussianSource normal(deriveSeed(seed_, "image.noise", frame_index));
  for (int r = 0; r < image.rows; ++r) {
    uint8_t* row = image.ptr<uint8_t>(r);
    for (int c = 0; c < image.cols; ++c) {
      const double v = std::nearbyint(row[c] + sigma * normal());
      row[c] = static_cast<uint8_t>(v < 0.0 ? 0.0 : (v > 255.0 ? 255.0 : v));
    }
  }
}

}  // namespace sirvio::sim

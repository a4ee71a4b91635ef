#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

// The range-feature score per image (the paper's Fig. 7) and what the selector made of it.
namespace sirvio {

struct ScoreSample {
  double t = 0.0;
  double score = 0.0;  // λ_min(G) at the LRF pixel; NaN when the pixel is off the image
  Eigen::Vector2d lrf_px = Eigen::Vector2d::Zero();
  bool has_range = false;
  double range = 0.0;      // the frame's LRF reading, when it has one
  bool triggered = false;  // both conditions held at this frame (known lookahead frames later)
  bool created = false;    // ... and the feature was tracked to the present and entered
  uint64_t track_id = 0;   // the range feature's id, when created
};

// Writes "#timestamp [ns],score,lrf_u,lrf_v,has_range,range [m],triggered,created,track_id";
// refuses an existing file unless overwrite is true.
void writeScoreSeries(const std::string& path, const std::vector<ScoreSample>& series,
                      bool overwrite);

}  // namespace sirvio

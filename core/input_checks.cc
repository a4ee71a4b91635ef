#include "core/input_checks.h"

#include <cmath>
#include <cstdio>

namespace sirvio {

namespace {

std::string number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", x);
  return text;
}

}  // namespace

std::string lrfReadingProblem(double range, const LrfOptions& lrf) {
  if (!std::isfinite(range)) return "LRF range " + number(range) + " is not finite";
  if (!(range > 0.0)) return "LRF range " + number(range) + " m is not positive";
  if (range > lrf.max_range + 5.0 * lrf.sigma)
    return "LRF range " + number(range) + " m is beyond max_range " + number(lrf.max_range) +
           " m";
  return "";
}

std::string frameTracksProblem(const FrameTracks& tracks, const LrfOptions& lrf) {
  for (const Observation& o : tracks.obs) {
    const std::string track = "track " + std::to_string(o.track_id);
    if (!o.uv.allFinite()) return track + ": non-finite observation";
    if (o.track_length < 1) return track + ": track_length " + std::to_string(o.track_length);
    if (o.is_range_feature) {
      const std::string problem = lrfReadingProblem(o.range, lrf);
      if (!problem.empty()) return track + " (range feature): " + problem;
    }
  }
  if (tracks.range) return lrfReadingProblem(tracks.range->range, lrf);
  return "";
}

double clockJumpThreshold(const ImuOptions& imu) { return 10.0 / imu.rate_hz; }

}  // namespace sirvio

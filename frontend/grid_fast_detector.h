#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "frontend/frontend_options.h"

// FAST corners (OpenCV) spread over the image by a grid of tiles, as in xVIO: each tile is
// topped up to its share of max_features with its strongest corners, away from the points
// already tracked, so that lost tracks are refilled where they were lost.
namespace sirvio {

class GridFastDetector {
 public:
  explicit GridFastDetector(const FrontendOptions& options);

  // New corners (pixel centres) for an 8-bit grey image, at least min_distance_px from every
  // point of `existing` and `masked_only` and from each other, at least border_px inside the
  // image, and at most `budget` in total. Each tile is topped up to its share of max_features
  // counting only `existing` (so range features, passed as masked_only, cost no ordinary
  // slot); tiles are served round robin, emptiest first, strongest corners first.
  std::vector<cv::Point2f> detect(const cv::Mat& image, const std::vector<cv::Point2f>& existing,
                                  int budget,
                                  const std::vector<cv::Point2f>& masked_only = {}) const;

 private:
  FrontendOptions options_;
};

}  // namespace sirvio

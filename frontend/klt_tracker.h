#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "frontend/frontend_options.h"

// Pyramidal Lucas-Kanade tracking (Bouguet 2000, cv::calcOpticalFlowPyrLK) on pyramids built
// once per image, with a forward-backward consistency check: a point tracked into the next
// image and back must land within forward_backward_threshold_px of where it started.
namespace sirvio {

// An image pyramid as cv::buildOpticalFlowPyramid makes it (with derivatives), reusable as
// "previous" and "next" image of calcOpticalFlowPyrLK.
struct ImagePyramid {
  std::vector<cv::Mat> levels;
  cv::Size size;
};

class KltTracker {
 public:
  explicit KltTracker(const FrontendOptions& options);

  ImagePyramid buildPyramid(const cv::Mat& image) const;

  // Tracks `from` (pixels in `prev`) into `next`. `to` holds the initial guesses when
  // use_guess is true (e.g. predicted from an IMU rotation) and the tracked points on return;
  // ok[i] is true for a point that converged both ways, passed the forward-backward check
  // and lies at least border_px inside the image.
  void track(const ImagePyramid& prev, const ImagePyramid& next,
             const std::vector<cv::Point2f>& from, std::vector<cv::Point2f>* to,
             std::vector<bool>* ok, bool use_guess = false) const;

 private:
  FrontendOptions options_;
  cv::Size window_;
  cv::TermCriteria criteria_;
};

}  // namespace sirvio

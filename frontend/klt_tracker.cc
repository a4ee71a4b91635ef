#include "frontend/klt_tracker.h"

#include <opencv2/video/tracking.hpp>

namespace sirvio {

KltTracker::KltTracker(const FrontendOptions& options)
    : options_(options),
      window_(options.window_size, options.window_size),
      criteria_(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.max_iterations,
                options.epsilon) {}

ImagePyramid KltTracker::buildPyramid(const cv::Mat& image) const {
  ImagePyramid pyramid;
  cv::buildOpticalFlowPyramid(image, pyramid.levels, window_, options_.pyramid_levels, true);
  pyramid.size = image.size();
  return pyramid;
}

void KltTracker::track(const ImagePyramid& prev, const ImagePyramid& next,
                       const std::vector<cv::Point2f>& from, std::vector<cv::Point2f>* to,
                       std::vector<bool>* ok, bool use_guess) const {
  ok->assign(from.size(), false);
  if (from.empty()) {
    to->clear();
    return;
  }
  if (!use_guess || to->size() != from.size()) *to = from;
  std::vector<uchar> status_fwd, status_bwd;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(prev.levels, next.levels, from, *to, status_fwd, err, window_,
                           options_.pyramid_levels, criteria_, cv::OPTFLOW_USE_INITIAL_FLOW);
  // Backward from the forward result with no prior (Kalal et al. 2010): a consistent track
  // returns to where it started.
  std::vector<cv::Point2f> back = *to;
  cv::calcOpticalFlowPyrLK(next.levels, prev.levels, *to, back, status_bwd, err, window_,
                           options_.pyramid_levels, criteria_, cv::OPTFLOW_USE_INITIAL_FLOW);
  const double fb2 = options_.forward_backward_threshold_px * options_.forward_backward_threshold_px;
  const double b = options_.border_px;
  const double max_x = next.size.width - 1 - b, max_y = next.size.height - 1 - b;
  for (size_t i = 0; i < from.size(); ++i) {
    if (!status_fwd[i] || !status_bwd[i]) continue;
    const cv::Point2f d = back[i] - from[i];
    if (d.x * d.x + d.y * d.y > fb2) continue;
    const cv::Point2f& p = (*to)[i];
    if (!(p.x >= b && p.y >= b && p.x <= max_x && p.y <= max_y)) continue;
    (*ok)[i] = true;
  }
}

}  // namespace sirvio

#include "frontend/template_aligner.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace sirvio {

TemplateAligner::TemplateAligner(const DriftCorrectionOptions& options)
    : options_(options),
      criteria_(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.max_iterations,
                options.epsilon) {}

void TemplateAligner::smooth(cv::Mat* image) const {
  const int k = options_.gauss_filter_size;
  if (k > 1) cv::GaussianBlur(*image, *image, cv::Size(k, k), 0.0, 0.0, cv::BORDER_REPLICATE);
}

TrackTemplate TemplateAligner::capture(const cv::Mat& image, const cv::Point2f& px) const {
  TrackTemplate t;
  const int n = options_.patch_size, r = options_.gauss_filter_size / 2;
  // Smoothed here, with the real neighbours, not inside ECC: ECC would blur the small
  // template against its own reflected border while the image is blurred with its true
  // surroundings, and that mismatch alone moves the aligned centre by a tenth of a pixel.
  cv::Mat wide;
  cv::getRectSubPix(image, cv::Size(n + 2 * r, n + 2 * r), px, wide, CV_32F);
  smooth(&wide);
  t.patch = wide(cv::Rect(r, r, n, n)).clone();
  const float c = 0.5f * static_cast<float>(n - 1);
  t.warp = cv::Matx23f(1, 0, px.x - c, 0, 1, px.y - c);
  return t;
}

double TemplateAligner::urgency(const TrackTemplate& t) const {
  const double by_frames = static_cast<double>(t.frames) / options_.every_frames;
  const double step = std::log(options_.scale_step);
  const double by_scale = step > 0.0 ? std::abs(t.log_scale) / step : 0.0;
  return std::max(by_frames, by_scale);
}

AlignResult TemplateAligner::align(const cv::Mat& image, const cv::Point2f& px,
                                   TrackTemplate* t) const {
  AlignResult r;
  const float c = 0.5f * static_cast<float>(options_.patch_size - 1);
  cv::Matx23f w = t->warp;
  // Last warp's linear part, translated so that the template centre lands on px.
  w(0, 2) = px.x - (w(0, 0) * c + w(0, 1) * c);
  w(1, 2) = px.y - (w(1, 0) * c + w(1, 1) * c);
  // Region of interest: the template's footprint under w plus a margin for the search;
  // ECC smooths, differentiates and warps its whole input, so it gets only this.
  const float n1 = static_cast<float>(options_.patch_size - 1);
  float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
  for (float u : {0.0f, n1})
    for (float v : {0.0f, n1}) {
      const float x = w(0, 0) * u + w(0, 1) * v + w(0, 2);
      const float y = w(1, 0) * u + w(1, 1) * v + w(1, 2);
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  const float m = static_cast<float>(options_.margin_px);
  const cv::Rect box(cv::Point(static_cast<int>(std::floor(x0 - m)), static_cast<int>(std::floor(y0 - m))),
                     cv::Point(static_cast<int>(std::ceil(x1 + m)) + 1, static_cast<int>(std::ceil(y1 + m)) + 1));
  // A footprint that leaves the image would be matched on part of the template only, and
  // near the edge the smoothing has no true neighbours: such a track is dropped.
  const cv::Rect roi = box;
  if ((roi & cv::Rect(0, 0, image.cols, image.rows)) != roi) return r;
  // The margin keeps the ROI's own (replicated) border outside the footprint ECC samples.
  cv::Mat input;
  image(roi).convertTo(input, CV_32F);
  smooth(&input);
  cv::Mat warp(w);
  warp.at<float>(0, 2) -= static_cast<float>(roi.x);
  warp.at<float>(1, 2) -= static_cast<float>(roi.y);
  try {
    r.correlation = cv::findTransformECC(t->patch, input, warp, cv::MOTION_AFFINE, criteria_,
                                         cv::noArray(), 1);
  } catch (const cv::Exception&) {
    return r;  // ECC diverged (correlation turned negative) or met a singular system
  }
  warp.at<float>(0, 2) += static_cast<float>(roi.x);
  warp.at<float>(1, 2) += static_cast<float>(roi.y);
  const cv::Matx23f w_new(warp);
  const cv::Point2f centre(w_new(0, 0) * c + w_new(0, 1) * c + w_new(0, 2),
                           w_new(1, 0) * c + w_new(1, 1) * c + w_new(1, 2));
  if (!(std::isfinite(centre.x) && std::isfinite(centre.y))) return r;
  if (!(r.correlation >= options_.min_correlation)) return r;
  const cv::Point2f d = centre - px;
  if (d.x * d.x + d.y * d.y > options_.max_shift_px * options_.max_shift_px) return r;
  r.scale = std::sqrt(std::abs(w_new(0, 0) * w_new(1, 1) - w_new(0, 1) * w_new(1, 0)));
  if (r.scale > options_.max_scale) {
    r.retired = true;
    return r;
  }
  r.ok = true;
  r.px = centre;
  t->warp = w_new;
  t->log_scale = 0.0;
  t->frames = 0;
  return r;
}

double imageScaleChange(const std::vector<cv::Point2f>& from, const std::vector<cv::Point2f>& to) {
  if (from.size() < 3 || from.size() != to.size()) return 1.0;
  cv::Point2d mp(0, 0), mq(0, 0);
  for (size_t i = 0; i < from.size(); ++i) mp += cv::Point2d(from[i]), mq += cv::Point2d(to[i]);
  mp /= static_cast<double>(from.size());
  mq /= static_cast<double>(from.size());
  double sp = 0.0, sq = 0.0;
  for (size_t i = 0; i < from.size(); ++i) {
    const cv::Point2d a = cv::Point2d(from[i]) - mp, b = cv::Point2d(to[i]) - mq;
    sp += a.dot(a);
    sq += b.dot(b);
  }
  return sp > 0.0 ? std::sqrt(sq / sp) : 1.0;
}

}  // namespace sirvio

#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "frontend/frontend_options.h"

// Drift correction for frame-to-frame KLT: each track keeps its patch from the image where
// it was detected (its template) and is re-aligned to it now and then with an affine warp by
// enhanced correlation maximisation (Evangelidis & Psarakis 2008, cv::findTransformECC).
//
// Why: KLT's translation-only model is biased under zoom, and tracking frame to frame sums
// that bias, so a track's error grows with the image scale change since it was born. An
// affine warp models the zoom, and aligning to the *first* patch (not the previous image)
// puts the track back on the point that was detected, so the error no longer accumulates.
namespace sirvio {

struct TrackTemplate {
  cv::Mat patch;       // CV_32FC1, patch_size², centred on the track where it was detected
  cv::Matx23f warp;    // template pixel -> image pixel, as of the last alignment
  double log_scale = 0.0;  // image scale change since the last alignment (sum of frame fits)
  int frames = 0;          // images since the last alignment (or detection)
};

struct AlignResult {
  bool ok = false;
  cv::Point2f px;             // the template centre in the image, when ok
  double correlation = 0.0;   // ECC's final correlation coefficient
  double scale = 1.0;         // the warp's scale since detection, sqrt(|det A|)
  bool retired = false;       // aligned, but the scale exceeds max_scale
};

class TemplateAligner {
 public:
  explicit TemplateAligner(const DriftCorrectionOptions& options);

  // The template of a track at px (subpixel) in image (CV_8UC1); its warp is the translation
  // that puts the template centre on px.
  TrackTemplate capture(const cv::Mat& image, const cv::Point2f& px) const;

  // How overdue the track's alignment is: the larger of frames / every_frames and
  // |log scale change| / log scale_step since the last one. Due at 1 or more.
  double urgency(const TrackTemplate& t) const;

  // Aligns the template to image around the KLT position px: starts from the last warp
  // moved so that its centre sits on px, on a small region of interest around it. Fails
  // (ok = false) when the footprint plus margin_px leaves the image, ECC does not converge,
  // the correlation is below min_correlation or the centre moves more than max_shift_px, and retires the track (ok = false,
  // retired = true) when the warp's scale exceeds max_scale; on success updates t (warp,
  // and the counters reset).
  AlignResult align(const cv::Mat& image, const cv::Point2f& px, TrackTemplate* t) const;

  const DriftCorrectionOptions& options() const { return options_; }

 private:
  void smooth(cv::Mat* image) const;  // the Gaussian pre-smoothing, in place

  DriftCorrectionOptions options_;
  cv::TermCriteria criteria_;
};

// The image scale change between two sets of matching pixels: the least-squares similarity
// scale sqrt(Σ|q − q̄|² / Σ|p − p̄|²) (Umeyama 1991). 1 for fewer than 3 points.
double imageScaleChange(const std::vector<cv::Point2f>& from, const std::vector<cv::Point2f>& to);

}  // namespace sirvio

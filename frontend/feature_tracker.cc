#include "frontend/feature_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include "core/error.h"
#include "frontend/min_eigen_score.h"

namespace sirvio {
namespace {

std::string timeText(double t) {
  std::ostringstream s;
  s.precision(12);
  s << t;
  return s.str();
}

}  // namespace

FeatureTracker::FeatureTracker(const FrontendOptions& options, const SensorOptions& sensors)
    : options_(options),
      camera_(sensors.camera.camera()),
      beam_(sensors.lrf.T_CL),
      detector_(options),
      klt_(options),
      rejector_(options, camera_),
      selector_(options.selector),
      aligner_(options.drift_correction) {
  options_.validate();
}

Eigen::Vector2d FeatureTracker::normalized(const cv::Point2f& px) const {
  return camera_.pixelToNormalized(Eigen::Vector2d(px.x, px.y));
}

void FeatureTracker::checkInput(const ImageFrame& frame,
                                const std::optional<RangeSample>& range) const {
  const std::string at = "frontend: image at t=" + timeText(frame.t);
  if (frame.image.empty()) throw Error(at + " is empty");
  if (frame.image.type() != CV_8UC1)
    throw Error(at + " is not 8-bit grey (CV_8UC1): it has " +
                std::to_string(frame.image.channels()) + " channel(s) of depth code " +
                std::to_string(frame.image.depth()));
  if (frame.image.cols != camera_.width() || frame.image.rows != camera_.height())
    throw Error(at + " is " + std::to_string(frame.image.cols) + "x" +
                std::to_string(frame.image.rows) + ", the camera is " +
                std::to_string(camera_.width()) + "x" + std::to_string(camera_.height()));
  if (!std::isfinite(frame.t)) throw Error(at + ": time is not finite");
  if (!buffer_.empty() && !(frame.t > buffer_.back().t))
    throw Error(at + " does not come after the previous image (t=" +
                timeText(buffer_.back().t) + ")");
  if (range && !(std::isfinite(range->range) && range->range > 0.0))
    throw Error(at + ": LRF range " + timeText(range->range) + " is not a positive number");
}

FrameTracks FeatureTracker::track(const ImageFrame& frame, const std::optional<RangeSample>& range,
                                  const std::optional<Eigen::Quaterniond>& R_prev_curr) {
  checkInput(frame, range);
  auto pyramid = std::make_shared<const ImagePyramid>(klt_.buildPyramid(frame.image));
  if (!buffer_.empty()) trackExisting(*buffer_.back().pyramid, *pyramid, R_prev_curr);

  BufferedFrame buffered{frame.t, pyramid, range, {}};
  if (range) buffered.lrf_px = beam_.pixel(camera_, range->range);
  else buffered.lrf_px = beam_.pixel(camera_, std::nullopt);
  ScoreSample sample;
  sample.t = frame.t;
  sample.has_range = range.has_value();
  sample.range = range ? range->range : 0.0;
  sample.score = std::numeric_limits<double>::quiet_NaN();
  if (buffered.lrf_px) {
    sample.lrf_px = *buffered.lrf_px;
    sample.score = minEigenScore(frame.image, *buffered.lrf_px, options_.selector.window);
  } else {
    sample.lrf_px.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  scores_.push_back(sample);
  buffer_.push_back(std::move(buffered));
  while (buffer_.size() > static_cast<size_t>(options_.selector.lookahead) + 1) buffer_.pop_front();

  if (auto fired = selector_.push(sample.score, sample.has_range && buffer_.back().lrf_px))
    createRangeFeature(*fired);

  detectNew(frame.image);

  FrameTracks out;
  out.t = frame.t;
  out.range = range;
  out.obs.reserve(tracks_.size());
  last_pixels_.clear();
  for (const auto& tr : tracks_) {
    Observation o;
    o.track_id = tr.id;
    o.uv = tr.xy;
    o.is_range_feature = tr.is_range_feature;
    o.range = tr.is_range_feature ? tr.range : 0.0;
    o.track_length = tr.length;
    out.obs.push_back(o);
    last_pixels_.emplace_back(tr.px.x, tr.px.y);
  }
  return out;
}

void FeatureTracker::trackExisting(const ImagePyramid& prev, const ImagePyramid& curr,
                                   const std::optional<Eigen::Quaterniond>& R_prev_curr) {
  if (tracks_.empty()) return;
  std::vector<cv::Point2f> from(tracks_.size()), to;
  for (size_t i = 0; i < tracks_.size(); ++i) from[i] = tracks_[i].px;
  bool guess = false;
  if (R_prev_curr) {
    // Rotation-only prediction: the bearing seen in the previous camera, rotated into the
    // current one (x_curr ∝ R_prev_currᵀ x_prev).
    const Eigen::Matrix3d R_curr_prev = R_prev_curr->toRotationMatrix().transpose();
    to.resize(from.size());
    for (size_t i = 0; i < tracks_.size(); ++i) {
      const Eigen::Vector3d b = R_curr_prev * tracks_[i].xy.homogeneous();
      to[i] = from[i];
      if (b.z() > 1e-6) {
        const Eigen::Vector2d uv = camera_.normalizedToPixel(b.hnormalized());
        if (uv.allFinite()) to[i] = cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
      }
    }
    guess = true;
  }
  std::vector<bool> ok;
  klt_.track(prev, curr, from, &to, &ok, guess);

  std::vector<Track> survivors;
  std::vector<Eigen::Vector2d> xy_prev, xy_curr;
  std::vector<cv::Point2f> px_prev;
  survivors.reserve(tracks_.size());
  for (size_t i = 0; i < tracks_.size(); ++i) {
    if (!ok[i]) continue;
    Track t = tracks_[i];
    xy_prev.push_back(t.xy);
    px_prev.push_back(t.px);
    t.px = to[i];
    t.xy = normalized(to[i]);
    ++t.length;
    xy_curr.push_back(t.xy);
    survivors.push_back(t);
  }
  const std::vector<bool> inlier = rejector_.inliers(xy_prev, xy_curr, R_prev_curr);
  tracks_.clear();
  std::vector<cv::Point2f> inlier_prev;
  for (size_t i = 0; i < survivors.size(); ++i)
    if (inlier[i]) {
      tracks_.push_back(survivors[i]);
      inlier_prev.push_back(px_prev[i]);
    }
  if (options_.drift_correction.enabled) correctDrift(curr.levels.front(), inlier_prev);
}

void FeatureTracker::correctDrift(const cv::Mat& image, const std::vector<cv::Point2f>& px_prev) {
  // After RANSAC, so that the epipolar test sees KLT's frame-to-frame motion; the alignment
  // then replaces the KLT position by the template centre (drift reset).
  std::vector<cv::Point2f> px_curr(tracks_.size());
  for (size_t i = 0; i < tracks_.size(); ++i) px_curr[i] = tracks_[i].px;
  const double log_scale = std::log(imageScaleChange(px_prev, px_curr));
  std::vector<std::pair<double, size_t>> due;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    TrackTemplate& tmpl = tracks_[i].tmpl;
    tmpl.log_scale += log_scale;
    ++tmpl.frames;
    if (tmpl.patch.empty()) continue;
    const double u = aligner_.urgency(tmpl);
    if (u >= 1.0) due.emplace_back(u, i);
  }
  // A bounded number per image, the most overdue first: the others keep KLT's position and
  // wait, their drift still small (it grows with the scale change since the last alignment).
  const size_t budget = static_cast<size_t>(options_.drift_correction.max_per_frame);
  if (due.size() > budget) {
    std::nth_element(due.begin(), due.begin() + budget, due.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    due.resize(budget);
  }
  std::vector<bool> dropped(tracks_.size(), false);
  for (const auto& [u, i] : due) {
    Track& t = tracks_[i];
    ++alignments_;
    const AlignResult r = aligner_.align(image, t.px, &t.tmpl);
    if (!r.ok) {
      ++(r.retired ? scale_retirements_ : alignment_drops_);
      dropped[i] = true;
      continue;
    }
    t.px = r.px;
    t.xy = normalized(r.px);
  }
  std::vector<Track> kept;
  kept.reserve(tracks_.size());
  for (size_t i = 0; i < tracks_.size(); ++i)
    if (!dropped[i]) kept.push_back(std::move(tracks_[i]));
  tracks_ = std::move(kept);
}

void FeatureTracker::createRangeFeature(size_t frame_index) {
  // The buffer holds frames frame_index .. now; the triggering frame is its front.
  ScoreSample& sample = scores_.at(frame_index);
  sample.triggered = true;
  const BufferedFrame& first = buffer_.front();
  if (!first.range || !first.lrf_px) return;

  RangeFeatureRecord record;
  record.t_created = first.t;
  record.range = first.range->range;
  cv::Point2f px(static_cast<float>(first.lrf_px->x()), static_cast<float>(first.lrf_px->y()));
  record.times.push_back(first.t);
  record.pixels.emplace_back(px.x, px.y);
  // Track it frame to frame through the buffer to the present, so that it enters with its
  // true history: track_length counts its creation frame.
  for (size_t k = 1; k < buffer_.size(); ++k) {
    std::vector<cv::Point2f> to;
    std::vector<bool> ok;
    klt_.track(*buffer_[k - 1].pyramid, *buffer_[k].pyramid, {px}, &to, &ok);
    if (!ok[0]) return;
    px = to[0];
    record.times.push_back(buffer_[k].t);
    record.pixels.emplace_back(px.x, px.y);
  }
  const double min_sep = options_.selector.min_separation_px;
  for (const auto& other : tracks_) {
    if (!other.is_range_feature) continue;
    const cv::Point2f d = other.px - px;
    if (d.x * d.x + d.y * d.y < min_sep * min_sep) return;
  }
  Track t{next_id_++, px, normalized(px), static_cast<int>(buffer_.size()), true, record.range, {}};
  if (options_.drift_correction.enabled) {
    // The template is the creation frame's patch; the frames since then count towards the
    // next alignment.
    const cv::Point2f px0(static_cast<float>(first.lrf_px->x()), static_cast<float>(first.lrf_px->y()));
    t.tmpl = aligner_.capture(first.pyramid->levels.front(), px0);
    t.tmpl.frames = static_cast<int>(buffer_.size()) - 1;
  }
  record.track_id = t.id;
  tracks_.push_back(t);
  sample.created = true;
  sample.track_id = t.id;
  range_features_.push_back(std::move(record));
}

void FeatureTracker::detectNew(const cv::Mat& image) {
  std::vector<cv::Point2f> ordinary, ranged;
  ordinary.reserve(tracks_.size());
  for (const auto& t : tracks_) (t.is_range_feature ? ranged : ordinary).push_back(t.px);
  // Range features come on top of max_features: they never cost an ordinary slot.
  const int budget = options_.max_features - static_cast<int>(ordinary.size());
  for (const auto& p : detector_.detect(image, ordinary, budget, ranged)) {
    tracks_.push_back(Track{next_id_++, p, normalized(p), 1, false, 0.0, {}});
    if (options_.drift_correction.enabled) tracks_.back().tmpl = aligner_.capture(image, p);
  }
}

}  // namespace sirvio

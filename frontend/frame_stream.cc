#include "frontend/frame_stream.h"

#include <utility>

namespace sirvio {

FrameStream::FrameStream(MeasurementSource& source, const SensorOptions& sensors,
                         double range_tolerance)
    : source_(source), inputs_(sensors, range_tolerance), tolerance_(range_tolerance) {}

void FrameStream::releasePending() {
  StreamEvent out;
  out.kind = StreamEvent::Kind::kFrame;
  out.frame.t = pending_->t;
  out.frame.index = frames_++;
  out.frame.has_image = true;
  out.frame.range = inputs_.takeRangeAt(pending_->t);
  out.frame.R_prev_curr = inputs_.takeRotationSincePrevious(pending_->t);
  out.frame.image = std::move(*pending_);
  pending_.reset();
  ready_.push_back(std::move(out));
  for (auto& e : held_) ready_.push_back(std::move(e));
  held_.clear();
}

bool FrameStream::next(StreamEvent* event) {
  while (ready_.empty() && !source_done_) {
    MeasurementEvent e;
    if (!source_.next(&e)) {
      source_done_ = true;
      if (pending_) releasePending();
      break;
    }
    if (pending_ && e.t() > pending_->t + tolerance_) releasePending();
    switch (e.kind) {
      case MeasurementEvent::Kind::kImu: {
        // Feature-level sources need no gyro rotation; do not let the samples pile up.
        if (!source_.yieldsTracks()) inputs_.addImu(e.imu);
        StreamEvent out;
        out.imu = e.imu;
        out.truth = e.truth;
        (pending_ ? held_ : ready_).push_back(std::move(out));
        break;
      }
      case MeasurementEvent::Kind::kRange:
        if (!source_.yieldsTracks()) inputs_.addRange(e.range);
        break;
      case MeasurementEvent::Kind::kImage:
        if (pending_) releasePending();
        pending_ = std::move(e.image);
        break;
      case MeasurementEvent::Kind::kTracks: {
        StreamEvent out;
        out.kind = StreamEvent::Kind::kFrame;
        out.frame.t = e.tracks.t;
        out.frame.index = frames_++;
        out.frame.range = e.tracks.range;
        out.frame.tracks = std::move(e.tracks);
        ready_.push_back(std::move(out));
        break;
      }
    }
  }
  if (ready_.empty()) return false;
  *event = std::move(ready_.front());
  ready_.pop_front();
  return true;
}

}  // namespace sirvio

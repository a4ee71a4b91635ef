#include "core/measurement_source.h"

#include <filesystem>

#include "core/time.h"
#include "core/tracks_io.h"

namespace sirvio {

namespace fs = std::filesystem;

double MeasurementEvent::t() const {
  switch (kind) {
    case Kind::kImu: return imu.t;
    case Kind::kRange: return range.t;
    case Kind::kImage: return image.t;
    case Kind::kTracks: return tracks.t;
  }
  return imu.t;
}

std::string DatasetSource::tracksPath(const std::string& root) {
  const fs::path mav0 = fs::is_directory(fs::path(root) / "mav0") ? fs::path(root) / "mav0"
                                                                   : fs::path(root);
  const fs::path tracks = mav0 / "tracks0" / "data.csv";
  return fs::is_regular_file(tracks) ? tracks.string() : std::string();
}

DatasetSource::DatasetSource(const std::string& root, const SensorOptions& defaults)
    : reader_(root, defaults) {
  const std::string tracks = tracksPath(root);
  if (tracks.empty()) return;
  if (reader_.imageCount() > 0)
    throw Error(tracks, 0, "a dataset holds either cam0 images or tracks0 FrameTracks, not both");
  tracks_ = readFrameTracks(tracks);
}

size_t DatasetSource::frameCount() const {
  return tracks_.empty() ? reader_.imageCount() : tracks_.size();
}

bool DatasetSource::next(MeasurementEvent* event) {
  if (!lookahead_ && !reader_done_) {
    DatasetEvent e;
    if (reader_.next(&e))
      lookahead_ = std::move(e);
    else
      reader_done_ = true;
  }
  const bool tracks_left = next_tracks_ < tracks_.size();
  if (!lookahead_ && !tracks_left) return false;
  // Tracks come after the IMU sample and LRF reading of their own time (as images do);
  // compare whole nanoseconds, never seconds.
  if (tracks_left && (!lookahead_ || toNanoseconds(tracks_[next_tracks_].t) <
                                         toNanoseconds(lookahead_->kind == DatasetEvent::Kind::kImu
                                                           ? lookahead_->imu.t
                                                           : lookahead_->range.t))) {
    event->kind = MeasurementEvent::Kind::kTracks;
    event->tracks = std::move(tracks_[next_tracks_++]);
    event->truth.reset();
    return true;
  }
  DatasetEvent& e = *lookahead_;
  event->truth.reset();
  switch (e.kind) {
    case DatasetEvent::Kind::kImu:
      event->kind = MeasurementEvent::Kind::kImu;
      event->imu = e.imu;
      break;
    case DatasetEvent::Kind::kRange:
      event->kind = MeasurementEvent::Kind::kRange;
      event->range = e.range;
      break;
    case DatasetEvent::Kind::kImage:
      event->kind = MeasurementEvent::Kind::kImage;
      event->image = std::move(e.image);
      break;
  }
  lookahead_.reset();
  return true;
}

}  // namespace sirvio

#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/types.h"

// A time-ordered source of measurement events: IMU samples, LRF readings, and frames, either
// images (for the front-end) or FrameTracks (the simulator's feature-level mode, or a
// dataset's tracks0/). Datasets implement it here; sim/simulation_source.h adapts the
// in-memory SimulationStream, so that every program runs the same loop over either
// (frontend/frame_stream.h pairs each image with its LRF reading and gyro rotation).
namespace sirvio {

struct MeasurementEvent {
  enum class Kind { kImu, kRange, kImage, kTracks };
  Kind kind = Kind::kImu;
  ImuSample imu;                  // kImu
  std::optional<NavState> truth;  // kImu, when the source knows the truth at the sample
  RangeSample range;              // kRange
  ImageFrame image;               // kImage
  FrameTracks tracks;             // kTracks: observations and the frame's LRF reading

  double t() const;
};

class MeasurementSource {
 public:
  // The next event in time order (at one time: IMU, then range, then image or tracks);
  // false at the end.
  virtual bool next(MeasurementEvent* event) = 0;
  // True when frames come as FrameTracks (no images, no front-end to run).
  virtual bool yieldsTracks() const = 0;
  // Frames (images or FrameTracks) the whole source holds, for progress reports.
  virtual size_t frameCount() const = 0;
  virtual ~MeasurementSource() = default;
};

// A dataset as a MeasurementSource. A dataset holding mav0/tracks0/data.csv (and no cam0
// images) yields its FrameTracks as kTracks events, merged into the time order of the IMU and
// LRF streams.
class DatasetSource : public MeasurementSource {
 public:
  // `root` is SEQ or SEQ/mav0; `defaults` as for DatasetReader.
  DatasetSource(const std::string& root, const SensorOptions& defaults);

  bool next(MeasurementEvent* event) override;
  bool yieldsTracks() const override { return !tracks_.empty(); }
  size_t frameCount() const override;

  const DatasetReader& reader() const { return reader_; }

  // The tracks file of a dataset, or "" when it has none.
  static std::string tracksPath(const std::string& root);

 private:
  DatasetReader reader_;
  std::vector<FrameTracks> tracks_;
  size_t next_tracks_ = 0;
  std::optional<DatasetEvent> lookahead_;
  bool reader_done_ = false;
};

}  // namespace sirvio

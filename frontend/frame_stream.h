#pragma once

#include <Eigen/Geometry>
#include <deque>
#include <optional>

#include "core/measurement_source.h"
#include "core/types.h"
#include "frontend/frame_inputs.h"

// The sensor-synchronisation loop every program runs: reads a MeasurementSource and yields,
// in time order, IMU samples and frames. An image is held until every stream has passed its
// time plus the range tolerance, so that its LRF reading (which may come just after it) and
// the gyro up to it are in; it then comes out with the nearest LRF reading within the
// tolerance and the camera rotation since the previous image (FrameInputs), followed by the
// IMU samples read while it waited. FrameTracks from the source (feature-level mode) already
// carry their LRF reading and come out as they are.
//
// The order is what core/estimator.h asks: every IMU sample with t <= frame.t comes before the
// frame.
namespace sirvio {

struct StreamFrame {
  double t = 0.0;
  size_t index = 0;  // 0, 1, ... in the order frames come out
  bool has_image = false;
  ImageFrame image;                               // when has_image
  FrameTracks tracks;                             // when !has_image: the source's tracks
  std::optional<RangeSample> range;               // the LRF reading paired with the frame
  std::optional<Eigen::Quaterniond> R_prev_curr;  // camera rotation since the last image
};

struct StreamEvent {
  enum class Kind { kImu, kFrame };
  Kind kind = Kind::kImu;
  ImuSample imu;                  // kImu
  std::optional<NavState> truth;  // kImu, when the source knows it
  StreamFrame frame;              // kFrame
};

class FrameStream {
 public:
  // The source must outlive the stream.
  FrameStream(MeasurementSource& source, const SensorOptions& sensors,
              double range_tolerance = 0.005);

  // The next IMU sample or frame; false at the end.
  bool next(StreamEvent* event);

  size_t frameCount() const { return source_.frameCount(); }
  bool yieldsTracks() const { return source_.yieldsTracks(); }

 private:
  void releasePending();

  MeasurementSource& source_;
  FrameInputs inputs_;
  double tolerance_;
  std::optional<ImageFrame> pending_;
  std::deque<StreamEvent> held_;   // IMU samples read while pending_ waits
  std::deque<StreamEvent> ready_;  // events to hand out, in time order
  size_t frames_ = 0;
  bool source_done_ = false;
};

}  // namespace sirvio

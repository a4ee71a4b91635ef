#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <deque>
#include <optional>

#include "core/sensor_options.h"
#include "core/types.h"

// What FeatureTracker::track needs besides the image, from the other streams: the LRF
// reading taken at the image (nearest in time, within a tolerance) and the camera rotation
// since the previous image, integrated from the gyro (bias not removed; it only seeds KLT and
// RANSAC). Feed samples in time order; ask for an image once every sample up to
// t + range_tolerance has been added.
namespace sirvio {

class FrameInputs {
 public:
  FrameInputs(const SensorOptions& sensors, double range_tolerance = 0.005);

  void addImu(const ImuSample& sample);
  void addRange(const RangeSample& sample);

  // The LRF reading nearest to t within the tolerance, if any. Consumes: readings older than
  // t − tolerance are dropped, so ask in increasing t.
  std::optional<RangeSample> takeRangeAt(double t);
  // R_prev_curr of the camera between the previous call's time and t, from the gyro held
  // piecewise constant (core/imu_intervals.h); nullopt on the first call or when the gyro
  // does not cover the span. Consumes: t becomes the next call's start and samples before
  // it are dropped, so call it once per image.
  std::optional<Eigen::Quaterniond> takeRotationSincePrevious(double t);

 private:
  Eigen::Matrix3d R_IC_;
  double tolerance_;
  std::deque<ImuSample> imu_;
  std::deque<RangeSample> ranges_;
  std::optional<double> last_image_t_;
};

}  // namespace sirvio

#include "frontend/frame_inputs.h"

#include <cmath>

#include "core/imu_intervals.h"
#include "core/so3.h"

namespace sirvio {

FrameInputs::FrameInputs(const SensorOptions& sensors, double range_tolerance)
    : R_IC_(sensors.camera.T_IC.linear()), tolerance_(range_tolerance) {}

void FrameInputs::addImu(const ImuSample& sample) { imu_.push_back(sample); }

void FrameInputs::addRange(const RangeSample& sample) { ranges_.push_back(sample); }

std::optional<RangeSample> FrameInputs::takeRangeAt(double t) {
  while (!ranges_.empty() && ranges_.front().t < t - tolerance_) ranges_.pop_front();
  std::optional<RangeSample> best;
  for (const auto& r : ranges_) {
    if (r.t > t + tolerance_) break;
    if (!best || std::abs(r.t - t) < std::abs(best->t - t)) best = r;
  }
  return best;
}

std::optional<Eigen::Quaterniond> FrameInputs::takeRotationSincePrevious(double t) {
  const std::optional<double> t0 = last_image_t_;
  last_image_t_ = t;
  if (!t0) return std::nullopt;
  // Keep the newest sample at or before t0: its rate holds from t0 on.
  while (imu_.size() > 1 && imu_[1].t <= *t0) imu_.pop_front();
  if (imu_.empty() || imu_.front().t > *t0) return std::nullopt;
  Eigen::Matrix3d R_Iprev_Icurr = Eigen::Matrix3d::Identity();
  forEachImuInterval(imu_, *t0, t, [&](const ImuSample& s, double dt) {
    R_Iprev_Icurr = R_Iprev_Icurr * so3::Exp(s.gyro * dt);
  });
  // The gyro must reach t, or the last part of the span would be guessed.
  if (imu_.back().t < t - 0.05) return std::nullopt;
  const Eigen::Matrix3d R_Cprev_Ccurr = R_IC_.transpose() * R_Iprev_Icurr * R_IC_;
  return Eigen::Quaterniond(R_Cprev_Ccurr).normalized();
}

}  // namespace sirvio

#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <opencv2/core/mat.hpp>
#include <vector>

// Measurement and state types shared by every module (ARCHITECTURE.md, "Interfaces").
// Times are seconds (double) inside the library.
namespace sirvio {

struct ImuSample {
  double t = 0.0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // rad/s, in I
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // specific force, m/s², in I
};

struct RangeSample {
  double t = 0.0;
  double range = 0.0;  // metres along the LRF beam
};

struct ImageFrame {
  double t = 0.0;
  cv::Mat image;  // 8-bit grey (CV_8UC1)
};

// One tracked image point in one frame.
struct Observation {
  uint64_t track_id = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // normalized, undistorted coordinates
  bool is_range_feature = false;
  double range = 0.0;    // LRF range at the range feature's first frame; 0 otherwise
  int track_length = 1;  // frames this track has been seen in, this one included
};

// What the front-end hands to a back-end for one image.
struct FrameTracks {
  double t = 0.0;
  std::vector<Observation> obs;
  std::optional<RangeSample> range;  // the LRF reading at this image, when there is one
};

// Navigation state of the IMU frame I in the world frame W.
struct NavState {
  double t = 0.0;
  Eigen::Vector3d p_WI = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_WI = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WI = Eigen::Quaterniond::Identity();
  Eigen::Vector3d b_g = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_a = Eigen::Vector3d::Zero();
};

// Error-state order [δp δv δθ δb_g δb_a]; δθ is a right perturbation: R = R̂ Exp(δθ).
namespace error_index {
constexpr int kPosition = 0;
constexpr int kVelocity = 3;
constexpr int kRotation = 6;
constexpr int kGyroBias = 9;
constexpr int kAccelBias = 12;
constexpr int kSize = 15;
}  // namespace error_index

using Covariance15 = Eigen::Matrix<double, 15, 15>;

struct InitialState {
  NavState state;
  Covariance15 covariance = Covariance15::Identity();
};

struct StateEstimate {
  NavState state;
  Covariance15 covariance = Covariance15::Identity();
};

}  // namespace sirvio

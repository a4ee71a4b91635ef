#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <opencv2/core/mat.hpp>
#include <vector>

// Measurement and state types shared by every module (docs/architecture.md, "Interfaces").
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

// The observations a back-end may use now: those tracked for at least min_track_length frames
// (range features included on the same terms, paper: "As it persists in being tracked...").
FrameTracks matureTracks(const FrameTracks& frame, int min_track_length);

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

using Matrix15 = Eigen::Matrix<double, 15, 15>;
using Vector15 = Eigen::Matrix<double, 15, 1>;

// x ⊞ δ in the order and convention above: p + δp, v + δv, R·Exp(δθ), b_g + δb_g, b_a + δb_a.
NavState boxplus(const NavState& x, const Vector15& delta);
// a ⊟ b, the δ with b ⊞ δ = a (δθ = Log(R_bᵀ R_a)); t is not compared.
Vector15 boxminus(const NavState& a, const NavState& b);

// What a back-end starts from: the state at the first IMU sample it will be given and the
// covariance of its error [δp δv δθ δb_g δb_a]. There is no default covariance: a prior that
// says nothing of its uncertainty is a caller's mistake, so one must be given (validate()
// throws Error for a non-finite state or a covariance that is not symmetric positive
// definite).
struct InitialState {
  NavState state;
  Matrix15 covariance;

  InitialState(const NavState& s, const Matrix15& P) : state(s), covariance(P) {}
  void validate(const std::string& source) const;
};

// A back-end's estimate: the state and the covariance of its error, in the order and
// right-perturbation convention above. A covariance nobody computed is NaN, not identity.
struct StateEstimate {
  NavState state;
  Matrix15 covariance = Matrix15::Constant(std::numeric_limits<double>::quiet_NaN());
};

}  // namespace sirvio

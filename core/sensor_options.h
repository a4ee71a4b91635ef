#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "core/config.h"
#include "core/pinhole_camera.h"

// Sensor models shared by the simulator, the front-end and both back-ends: the "sensors"
// section of a config file. Defaults are the paper's setup (docs/architecture.md, "Defaults").
namespace sirvio {

struct CameraOptions {
  int width = 640;
  int height = 480;
  double horizontal_fov_deg = 90.0;  // used when fx is 0
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  Eigen::Vector4d distortion = Eigen::Vector4d::Zero();  // radial-tangential k1 k2 p1 p2
  double rate_hz = 10.0;
  double pixel_noise_sigma = 1.0;                         // feature measurement noise, px
  Eigen::Isometry3d T_IC = Eigen::Isometry3d::Identity();  // camera frame into IMU frame

  PinholeCamera camera() const;

  template <class V>
  void visit(V& v) {
    v.field("width", width, "pixels", Check::atLeast(16));
    v.field("height", height, "pixels", Check::atLeast(16));
    v.field("horizontal_fov_deg", horizontal_fov_deg, "used when fx is 0",
            Check{0.0, 180.0, true, true, {}});
    v.field("fx", fx, "pixels; 0 derives fx = fy from the field of view", Check::nonNegative());
    v.field("fy", fy, "pixels", Check::nonNegative());
    v.field("cx", cx, "pixels; 0 with fx 0 means width/2", Check::nonNegative());
    v.field("cy", cy, "pixels", Check::nonNegative());
    v.field("distortion", distortion, "radial-tangential k1 k2 p1 p2");
    v.field("rate_hz", rate_hz, "image rate", Check::positive());
    v.field("pixel_noise_sigma", pixel_noise_sigma, "feature noise, pixels", Check::positive());
    v.field("T_IC", T_IC, "camera into IMU, row-major 4x4");
  }
};

// Continuous-time densities of the MPU-9250 (paper, "Sensor noise specifications").
struct ImuOptions {
  double rate_hz = 200.0;
  double gyro_noise_density = 0.0013;     // rad/s/√Hz
  double gyro_random_walk = 0.00013;      // rad/s²/√Hz
  double accel_noise_density = 0.0083;    // m/s²/√Hz
  double accel_random_walk = 0.00083;     // m/s³/√Hz

  template <class V>
  void visit(V& v) {
    v.field("rate_hz", rate_hz, "IMU rate", Check::positive());
    v.field("gyro_noise_density", gyro_noise_density, "rad/s/sqrt(Hz)", Check::nonNegative());
    v.field("gyro_random_walk", gyro_random_walk, "rad/s^2/sqrt(Hz)", Check::nonNegative());
    v.field("accel_noise_density", accel_noise_density, "m/s^2/sqrt(Hz)", Check::nonNegative());
    v.field("accel_random_walk", accel_random_walk, "m/s^3/sqrt(Hz)", Check::nonNegative());
  }
};

// DLEM-30 laser range finder; the beam is the LRF frame's z axis.
struct LrfOptions {
  double sigma = 1.0;  // m
  double min_range = 10.0;
  double max_range = 14000.0;
  double rate_hz = 0.0;  // 0: one reading per camera image (SensorOptions::lrfRateHz)
  Eigen::Isometry3d T_CL = Eigen::Isometry3d::Identity();  // LRF frame into camera frame

  template <class V>
  void visit(V& v) {
    v.field("sigma", sigma, "range noise, m", Check::positive());
    v.field("min_range", min_range, "m", Check::nonNegative());
    v.field("max_range", max_range, "m", Check::positive());
    v.field("rate_hz", rate_hz, "range rate, Hz (0: the camera rate)", Check::nonNegative());
    v.field("T_CL", T_CL, "LRF into camera, row-major 4x4; the beam is the LRF z axis");
  }
};

struct SensorOptions {
  CameraOptions camera;
  ImuOptions imu;
  LrfOptions lrf;
  Eigen::Vector3d gravity_W = Eigen::Vector3d(0.0, 0.0, -3.721);  // Mars

  template <class V>
  void visit(V& v) {
    v.section("camera", camera);
    v.section("imu", imu);
    v.section("lrf", lrf);
    v.field("gravity_W", gravity_W, "m/s^2 in the world frame (Mars: 0 0 -3.721)");
  }

  // The LRF's reading rate: its own, or the camera's when it has none.
  double lrfRateHz() const { return lrf.rate_hz > 0.0 ? lrf.rate_hz : camera.rate_hz; }

  // Checks between fields (min_range < max_range); throws Error naming `source`.
  void validate(const std::string& source) const;
};

}  // namespace sirvio

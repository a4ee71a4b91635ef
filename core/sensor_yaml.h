#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "core/sensor_options.h"

// The sensor.yaml files of a dataset in the EuRoC/ASL layout (one per sensor folder):
//
//   cam0: sensor_type camera, comment, T_BS, rate_hz, resolution [w, h], camera_model pinhole,
//         intrinsics [fu, fv, cu, cv], distortion_model radial-tangential,
//         distortion_coefficients [k1, k2, p1, p2]; sirvio adds pixel_noise_sigma.
//   imu0: sensor_type imu, comment, T_BS, rate_hz, gyroscope_noise_density,
//         gyroscope_random_walk, accelerometer_noise_density, accelerometer_random_walk;
//         sirvio adds gravity_W [x, y, z].
//   lrf0: sensor_type lrf, comment, T_BS, rate_hz, sigma, min_range, max_range.
//
// T_BS maps sensor coordinates into the body frame B, as {cols: 4, rows: 4, data: [16
// numbers, row-major]}. Readers change only the fields a file gives; an unknown key, a
// mistyped or out-of-range value is an Error naming the file, the line and the key.
namespace sirvio {

// Each returns the file's T_BS, or nothing when the file has none.
std::optional<Eigen::Isometry3d> readCameraYaml(const std::string& path, CameraOptions* camera);
std::optional<Eigen::Isometry3d> readImuYaml(const std::string& path, ImuOptions* imu,
                                             Eigen::Vector3d* gravity_W);
std::optional<Eigen::Isometry3d> readLrfYaml(const std::string& path, LrfOptions* lrf);

// File contents; the camera's intrinsics are written resolved (PinholeCamera), so a camera
// given by its field of view reads back with explicit fx, fy, cx, cy.
std::string cameraYaml(const CameraOptions& camera, const Eigen::Isometry3d& T_BC);
std::string imuYaml(const ImuOptions& imu, const Eigen::Vector3d& gravity_W,
                    const Eigen::Isometry3d& T_BI);
std::string lrfYaml(const LrfOptions& lrf, const Eigen::Isometry3d& T_BL);

}  // namespace sirvio

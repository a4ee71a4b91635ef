#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "core/config.h"
#include "core/sensor_options.h"
#include "core/types.h"
#include "sim/terrain/terrain.h"

// Straight constant-velocity, constant-attitude trajectories (paper, "Monte Carlo analysis
// setup" and "Scale observability"): the MAHD descent sampler and the horizontal scale test.
namespace sirvio::sim {

// Motion of the IMU frame I: p_WI(t) = p0 + v·t, R_WI constant, for t in [0, duration].
class ConstantVelocityTrajectory {
 public:
  ConstantVelocityTrajectory() = default;
  ConstantVelocityTrajectory(const Eigen::Vector3d& p0_WI, const Eigen::Vector3d& v_WI,
                             const Eigen::Quaterniond& q_WI, double duration);

  double duration() const { return duration_; }
  Eigen::Vector3d position(double t) const { return p0_WI_ + v_WI_ * t; }
  const Eigen::Vector3d& velocity() const { return v_WI_; }
  const Eigen::Quaterniond& orientation() const { return q_WI_; }
  // World acceleration and body rate: both zero, which is what makes scale unobservable
  // from the IMU alone.
  Eigen::Vector3d acceleration() const { return Eigen::Vector3d::Zero(); }
  Eigen::Vector3d angularVelocity() const { return Eigen::Vector3d::Zero(); }

  Eigen::Isometry3d T_WI(double t) const;
  // Pose, velocity and attitude at t; biases are left zero (the IMU model owns them).
  NavState state(double t) const;

 private:
  Eigen::Vector3d p0_WI_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_WI_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WI_ = Eigen::Quaterniond::Identity();
  double duration_ = 0.0;
};

// The "sim.trajectory" section.
struct TrajectoryOptions {
  // mahd_descent: landing point and horizontal velocity drawn at random, resampled until the
  //   constraints hold; descent: the same with landing_xy and horizontal_velocity given;
  // horizontal: the scale test, level flight at `velocity` start_altitude above the ground.
  std::string type = "mahd_descent";
  double start_altitude = 12000.0;  // m above the landing point (descents) or the ground
  double end_altitude = 200.0;      // m above the ground below the landing point
  double vertical_velocity = -56.0;          // m/s, the parachute's terminal velocity
  double horizontal_velocity_sigma = 15.0;   // m/s per axis (45 m/s 3σ)
  Eigen::Vector2d landing_xy = Eigen::Vector2d::Zero();           // descent
  Eigen::Vector2d horizontal_velocity = Eigen::Vector2d::Zero();  // descent, m/s
  Eigen::Vector2d start_xy = Eigen::Vector2d::Zero();             // horizontal
  Eigen::Vector3d velocity = Eigen::Vector3d(50.0, 0.0, 0.0);     // horizontal, m/s
  double duration = 200.0;                                        // horizontal, s
  double yaw_deg = 0.0;  // heading of the camera's x axis from W's x axis
  double landing_margin = 1000.0;  // m kept between a sampled landing point and the edge
  int max_attempts = 1000;
  bool require_lrf = true;       // LRF range within its limits along the whole trajectory
  double check_interval = 1.0;   // s between constraint checks (ends always checked)
  int fov_check_rays = 5;        // rays per image edge for the full-FOV check

  template <class V>
  void visit(V& v) {
    v.field("type", type, "mahd_descent | descent | horizontal",
            Check::oneOf({"mahd_descent", "descent", "horizontal"}));
    v.field("start_altitude", start_altitude,
            "m above the landing point (descents) or the ground (horizontal)", Check::positive());
    v.field("end_altitude", end_altitude, "m above the ground at the end of a descent",
            Check::positive());
    v.field("vertical_velocity", vertical_velocity, "m/s, descents (negative: down)",
            Check{std::nullopt, 0.0, false, true, {}});
    v.field("horizontal_velocity_sigma", horizontal_velocity_sigma,
            "m/s per axis, mahd_descent", Check::nonNegative());
    v.field("landing_xy", landing_xy, "m, descent");
    v.field("horizontal_velocity", horizontal_velocity, "m/s, descent");
    v.field("start_xy", start_xy, "m, horizontal");
    v.field("velocity", velocity, "m/s, horizontal");
    v.field("duration", duration, "s, horizontal", Check::positive());
    v.field("yaw_deg", yaw_deg, "camera heading, degrees");
    v.field("landing_margin", landing_margin, "m from the terrain edge, mahd_descent",
            Check::nonNegative());
    v.field("max_attempts", max_attempts, "resampling bound, mahd_descent", Check::atLeast(1));
    v.field("require_lrf", require_lrf, "LRF range within its limits throughout");
    v.field("check_interval", check_interval, "s between constraint checks", Check::positive());
    v.field("fov_check_rays", fov_check_rays, "rays per image edge", Check::atLeast(2));
  }
};

// R_WI that makes the camera look straight down (z_C = -z_W) with its x axis at `yaw_rad`
// from W's x axis, given the camera-IMU extrinsics T_IC.
Eigen::Quaterniond cameraDownAttitude(const Eigen::Isometry3d& T_IC, double yaw_rad);

// Why a trajectory breaks the constraints (empty when it meets them all): the camera stays
// above the terrain, rays through the image border and centre hit the terrain inside its
// bounds (terrain fills the whole FOV), and with require_lrf the beam's range lies in
// [min_range, max_range], all checked every check_interval seconds and at both ends.
std::string trajectoryViolation(const ConstantVelocityTrajectory& trajectory, const Terrain& terrain,
                                const SensorOptions& sensors, const TrajectoryOptions& options);

struct TrajectorySample {
  ConstantVelocityTrajectory trajectory;
  Eigen::Vector3d landing_point_W = Eigen::Vector3d::Zero();  // on the terrain (descents)
  int attempts = 0;
};

// The trajectory of `options` over `terrain`. mahd_descent draws from a generator seeded by
// `seed` until the constraints hold; after max_attempts it throws Error with the last reason.
// descent and horizontal are checked once and throw Error when they break a constraint.
TrajectorySample makeTrajectory(const TrajectoryOptions& options, const Terrain& terrain,
                                const SensorOptions& sensors, uint64_t seed);

}  // namespace sirvio::sim

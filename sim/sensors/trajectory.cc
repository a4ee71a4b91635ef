#include "sim/sensors/trajectory.h"

#include <cmath>
#include <map>
#include <random>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace sirvio::sim {

ConstantVelocityTrajectory::ConstantVelocityTrajectory(const Eigen::Vector3d& p0_WI,
                                                       const Eigen::Vector3d& v_WI,
                                                       const Eigen::Quaterniond& q_WI,
                                                       double duration)
    : p0_WI_(p0_WI), v_WI_(v_WI), q_WI_(q_WI.normalized()), duration_(duration) {}

Eigen::Isometry3d ConstantVelocityTrajectory::T_WI(double t) const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q_WI_.toRotationMatrix();
  T.translation() = position(t);
  return T;
}

NavState ConstantVelocityTrajectory::state(double t) const {
  NavState s;
  s.t = t;
  s.p_WI = position(t);
  s.v_WI = v_WI_;
  s.q_WI = q_WI_;
  return s;
}

Eigen::Quaterniond cameraDownAttitude(const Eigen::Isometry3d& T_IC, double yaw_rad) {
  // Camera x = W x, y = -W y, z = -W z is right-handed and looks down; then yaw about W z.
  const Eigen::Matrix3d R_WC = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                               Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  const Eigen::Matrix3d R_WI = R_WC * T_IC.linear().transpose();
  return Eigen::Quaterniond(R_WI).normalized();
}

namespace {

std::string at(double t) {
  std::ostringstream s;
  s << " at t = " << t << " s";
  return s.str();
}

// Pixels on the image border (fov_check_rays per edge, corners included) and the centre.
std::vector<Eigen::Vector2d> borderPixels(const PinholeCamera& camera, int per_edge) {
  const double w = camera.width() - 1.0, h = camera.height() - 1.0;
  std::vector<Eigen::Vector2d> px{{camera.cx(), camera.cy()}};
  for (int i = 0; i < per_edge; ++i) {
    const double s = static_cast<double>(i) / (per_edge - 1);
    px.emplace_back(s * w, 0.0);
    px.emplace_back(s * w, h);
    px.emplace_back(0.0, s * h);
    px.emplace_back(w, s * h);
  }
  return px;
}

}  // namespace

std::string trajectoryViolation(const ConstantVelocityTrajectory& trajectory,
                                const Terrain& terrain, const SensorOptions& sensors,
                                const TrajectoryOptions& options) {
  const PinholeCamera camera = sensors.camera.camera();
  const Eigen::Isometry3d& T_IC = sensors.camera.T_IC;
  const Eigen::Isometry3d T_IL = T_IC * sensors.lrf.T_CL;
  const Eigen::AlignedBox2d bounds = terrain.bounds();
  const double T = trajectory.duration();
  if (!(T > 0.0)) return "the trajectory has no duration";

  // The camera's straight path must not pass through the terrain (canyon walls).
  const Eigen::Vector3d p0_WC = trajectory.T_WI(0.0) * T_IC.translation();
  const Eigen::Vector3d path = trajectory.velocity() * T;
  if (path.norm() > 0.0 && terrain.intersect(p0_WC, path.normalized(), path.norm()))
    return "the straight path runs into the terrain";

  std::vector<Eigen::Vector3d> bearings_C;
  for (const auto& px : borderPixels(camera, options.fov_check_rays))
    bearings_C.push_back(camera.unproject(px).normalized());

  const int steps = std::max(1, static_cast<int>(std::ceil(T / options.check_interval)));
  for (int k = 0; k <= steps; ++k) {
    const double t = std::min(T, k * options.check_interval);
    const Eigen::Isometry3d T_WI = trajectory.T_WI(t);
    const Eigen::Isometry3d T_WC = T_WI * T_IC;
    const Eigen::Vector3d p_WC = T_WC.translation();
    if (!bounds.contains(p_WC.head<2>())) return "the camera leaves the terrain" + at(t);
    if (p_WC.z() <= terrain.height(p_WC.x(), p_WC.y()))
      return "the camera is below the terrain" + at(t);
    for (const auto& b_C : bearings_C) {
      const Eigen::Vector3d d_W = T_WC.linear() * b_C;
      if (d_W.z() >= 0.0) return "a ray of the field of view points at or above the horizon" + at(t);
      const double reach = (p_WC.z() - terrain.minHeight()) / -d_W.z() + 1.0;
      const auto hit = terrain.intersect(p_WC, d_W, reach);
      if (!hit || !bounds.contains(hit->point.head<2>()))
        return "the terrain does not fill the field of view" + at(t);
    }
    if (options.require_lrf) {
      const Eigen::Isometry3d T_WL = T_WI * T_IL;
      const Eigen::Vector3d beam = T_WL.linear().col(2);
      const auto hit = terrain.intersect(T_WL.translation(), beam, sensors.lrf.max_range);
      if (!hit || !bounds.contains(hit->point.head<2>())) {
        std::ostringstream s;
        s << "the LRF beam meets no terrain within max_range " << sensors.lrf.max_range << " m";
        return s.str() + at(t);
      }
      if (hit->distance < sensors.lrf.min_range) {
        std::ostringstream s;
        s << "the LRF range " << hit->distance << " m is below min_range "
          << sensors.lrf.min_range << " m";
        return s.str() + at(t);
      }
    }
  }
  return {};
}

namespace {

ConstantVelocityTrajectory descentThrough(const Eigen::Vector3d& landing_W,
                                          const Eigen::Vector2d& v_xy,
                                          const TrajectoryOptions& o,
                                          const Eigen::Quaterniond& q_WI) {
  const Eigen::Vector3d v(v_xy.x(), v_xy.y(), o.vertical_velocity);
  const Eigen::Vector3d p_end = landing_W + Eigen::Vector3d(0.0, 0.0, o.end_altitude);
  const double duration = (o.start_altitude - o.end_altitude) / -o.vertical_velocity;
  return ConstantVelocityTrajectory(p_end - v * duration, v, q_WI, duration);
}

}  // namespace

TrajectorySample makeTrajectory(const TrajectoryOptions& o, const Terrain& terrain,
                                const SensorOptions& sensors, uint64_t seed) {
  const Eigen::Quaterniond q_WI = cameraDownAttitude(sensors.camera.T_IC, o.yaw_deg * M_PI / 180.0);
  const Eigen::AlignedBox2d bounds = terrain.bounds();
  TrajectorySample out;

  if (o.type == "horizontal") {
    const Eigen::Vector3d p0(o.start_xy.x(), o.start_xy.y(),
                             terrain.height(o.start_xy.x(), o.start_xy.y()) + o.start_altitude);
    out.trajectory = ConstantVelocityTrajectory(p0, o.velocity, q_WI, o.duration);
    out.attempts = 1;
    if (auto why = trajectoryViolation(out.trajectory, terrain, sensors, o); !why.empty())
      throw Error("sim.trajectory: the horizontal trajectory breaks a constraint: " + why);
    return out;
  }
  if (o.type != "descent" && o.type != "mahd_descent")
    throw Error("sim.trajectory.type: unknown type '" + o.type + "'");
  if (!(o.vertical_velocity < 0.0))
    throw Error("sim.trajectory.vertical_velocity must be negative for a descent");
  if (!(o.start_altitude > o.end_altitude))
    throw Error("sim.trajectory: start_altitude must be above end_altitude for a descent");

  if (o.type == "descent") {
    const Eigen::Vector2d xy = o.landing_xy;
    out.landing_point_W = Eigen::Vector3d(xy.x(), xy.y(), terrain.height(xy.x(), xy.y()));
    out.trajectory = descentThrough(out.landing_point_W, o.horizontal_velocity, o, q_WI);
    out.attempts = 1;
    if (!bounds.contains(xy))
      throw Error("sim.trajectory.landing_xy lies outside the terrain");
    if (auto why = trajectoryViolation(out.trajectory, terrain, sensors, o); !why.empty())
      throw Error("sim.trajectory: the descent breaks a constraint: " + why);
    return out;
  }

  if (o.max_attempts < 1) throw Error("sim.trajectory.max_attempts must be at least 1");
  const Eigen::Vector2d lo = bounds.min() + Eigen::Vector2d::Constant(o.landing_margin);
  const Eigen::Vector2d hi = bounds.max() - Eigen::Vector2d::Constant(o.landing_margin);
  if (!(lo.array() < hi.array()).all())
    throw Error("sim.trajectory.landing_margin leaves no landing area on the terrain");

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y());
  std::normal_distribution<double> wind(0.0, o.horizontal_velocity_sigma);
  // Tally the reasons (without their times) so that the Error says what usually failed.
  std::map<std::string, int> reasons;
  for (int attempt = 1; attempt <= o.max_attempts; ++attempt) {
    const double x = ux(rng), y = uy(rng);
    const Eigen::Vector2d v_xy(wind(rng), wind(rng));
    out.landing_point_W = Eigen::Vector3d(x, y, terrain.height(x, y));
    out.trajectory = descentThrough(out.landing_point_W, v_xy, o, q_WI);
    out.attempts = attempt;
    const std::string why = trajectoryViolation(out.trajectory, terrain, sensors, o);
    if (why.empty()) return out;
    ++reasons[why.substr(0, why.find(" at t = "))];
  }
  std::string tally;
  for (const auto& [reason, n] : reasons)
    tally += (tally.empty() ? "" : "; ") + reason + " (" + std::to_string(n) + "x)";
  throw Error("sim.trajectory: no MAHD descent met the constraints in " +
              std::to_string(o.max_attempts) + " attempts: " + tally);
}

}  // namespace sirvio::sim

#include "sim/sensors/imu_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/so3.h"
#include "sim/sensors/trajectory.h"

namespace sirvio::sim {
namespace {

struct Stats {
  double mean = 0, sd = 0;
};

Stats stats(const std::vector<double>& x) {
  double sum = 0, sum2 = 0;
  for (double v : x) sum += v;
  const double mean = sum / x.size();
  for (double v : x) sum2 += (v - mean) * (v - mean);
  return {mean, std::sqrt(sum2 / (x.size() - 1))};
}

// Strapdown integration exact for a constant world acceleration sampled at the start of each
// interval: R ← R·Exp(ω dt), p ← p + v dt + ½ a dt², v ← v + a dt with a = R·f + g.
struct Integrator {
  Eigen::Matrix3d R;
  Eigen::Vector3d p, v, g;
  void step(const ImuSample& s, double dt) {
    const Eigen::Vector3d a = R * s.accel + g;
    p += v * dt + 0.5 * a * dt * dt;
    v += a * dt;
    R = R * so3::Exp(s.gyro * dt);
  }
};

TEST(ImuModel, NoiseFreeDescentIntegratesBackToTheGroundTruth) {
  SensorOptions sensors;
  sensors.camera.T_IC.linear() = so3::Exp(Eigen::Vector3d(0.1, -0.3, 0.5));
  const Eigen::Quaterniond q_WI = cameraDownAttitude(sensors.camera.T_IC, 0.3);
  const ConstantVelocityTrajectory traj({-2000, 1500, 12000}, {12.0, -20.0, -56.0}, q_WI, 200.0);
  ImuModel imu(sensors.imu, sensors.gravity_W, 5, /*noise=*/false);
  const double dt = imu.dt();
  Integrator in{q_WI.toRotationMatrix(), traj.position(0), traj.velocity(), sensors.gravity_W};
  double worst = 0.0;
  const int n = static_cast<int>(std::llround(200.0 / dt));
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    in.step(imu.measure(t, traj.orientation(), traj.acceleration(), traj.angularVelocity()), dt);
    worst = std::max(worst, (in.p - traj.position((k + 1) * dt)).norm());
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT((in.v - traj.velocity()).norm(), 1e-6);
  EXPECT_LT(so3::Log(Eigen::Matrix3d(in.R.transpose() * q_WI.toRotationMatrix())).norm(), 1e-9);
}

TEST(ImuModel, NoiseFreeRotatingAcceleratingMotionIntegratesExactly) {
  // Constant body rate and constant world acceleration: the specific force rotates with the
  // body, which a wrong frame or gravity sign in the model would turn into metres of error.
  ImuOptions o;
  const Eigen::Vector3d g(0, 0, -3.721), omega(0.05, -0.02, 0.1), a_W(0.3, -0.1, 0.2);
  ImuModel imu(o, g, 1, false);
  const double dt = imu.dt();
  const Eigen::Matrix3d R0 = so3::Exp(Eigen::Vector3d(0.2, 0.1, -0.4));
  const Eigen::Vector3d p0(1, 2, 3), v0(-4, 5, -6);
  Integrator in{R0, p0, v0, g};
  const int n = 2000;  // 10 s
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    const Eigen::Quaterniond q(Eigen::Matrix3d(R0 * so3::Exp(omega * t)));
    in.step(imu.measure(t, q, a_W, omega), dt);
  }
  const double T = n * dt;
  EXPECT_LT((in.p - (p0 + v0 * T + 0.5 * a_W * T * T)).norm(), 1e-6);
  EXPECT_LT((in.v - (v0 + a_W * T)).norm(), 1e-8);
  EXPECT_LT(so3::Log(Eigen::Matrix3d(in.R.transpose() * R0 * so3::Exp(omega * T))).norm(), 1e-9);
}

TEST(ImuModel, WhiteNoiseAndBiasWalkMatchTheDensities) {
  ImuOptions o;  // MPU-9250 at 200 Hz
  const Eigen::Vector3d g(0, 0, -3.721);
  ImuModel imu(o, g, 42, true);
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const int n = 100000;
  std::vector<std::vector<double>> gyro(3), accel(3), dbg(3), dba(3);
  Eigen::Vector3d bg_prev = imu.gyroBias(), ba_prev = imu.accelBias();
  for (int k = 0; k < n; ++k) {
    const ImuSample s = imu.measure(k * imu.dt(), q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    const Eigen::Vector3d ng = s.gyro - imu.gyroBias();
    const Eigen::Vector3d na = s.accel - (-g) - imu.accelBias();
    for (int i = 0; i < 3; ++i) {
      gyro[i].push_back(ng[i]);
      accel[i].push_back(na[i]);
      if (k > 0) {
        dbg[i].push_back(imu.gyroBias()[i] - bg_prev[i]);
        dba[i].push_back(imu.accelBias()[i] - ba_prev[i]);
      }
    }
    bg_prev = imu.gyroBias();
    ba_prev = imu.accelBias();
  }
  const double dt = 1.0 / o.rate_hz;
  const double sg = o.gyro_noise_density / std::sqrt(dt), sa = o.accel_noise_density / std::sqrt(dt);
  const double wg = o.gyro_random_walk * std::sqrt(dt), wa = o.accel_random_walk * std::sqrt(dt);
  EXPECT_DOUBLE_EQ(imu.gyroNoiseSigma(), sg);
  EXPECT_DOUBLE_EQ(imu.accelWalkSigma(), wa);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(stats(gyro[i]).sd, sg, 0.03 * sg) << "gyro axis " << i;
    EXPECT_NEAR(stats(accel[i]).sd, sa, 0.03 * sa) << "accel axis " << i;
    EXPECT_NEAR(stats(dbg[i]).sd, wg, 0.03 * wg) << "gyro walk axis " << i;
    EXPECT_NEAR(stats(dba[i]).sd, wa, 0.03 * wa) << "accel walk axis " << i;
    EXPECT_NEAR(stats(gyro[i]).mean, 0.0, 4.0 * sg / std::sqrt(n));
    EXPECT_NEAR(stats(accel[i]).mean, 0.0, 4.0 * sa / std::sqrt(n));
  }
}

TEST(ImuModel, DeterministicPerSeedAndOneGeneratorPerSource) {
  ImuOptions o;
  const Eigen::Vector3d g(0, 0, -3.721);
  ImuOptions louder = o;
  louder.accel_noise_density *= 10.0;  // changes the accel draws' scale, not the gyro's
  ImuModel a(o, g, 9), b(o, g, 9), c(o, g, 10), d(louder, g, 9);
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  bool differs = false;
  for (int k = 0; k < 100; ++k) {
    const ImuSample sa = a.measure(k * 0.005, q, z, z), sb = b.measure(k * 0.005, q, z, z);
    const ImuSample sc = c.measure(k * 0.005, q, z, z), sd = d.measure(k * 0.005, q, z, z);
    EXPECT_EQ(sa.gyro, sb.gyro);
    EXPECT_EQ(sa.accel, sb.accel);
    EXPECT_EQ(sa.gyro, sd.gyro);
    differs |= sa.gyro != sc.gyro;
  }
  EXPECT_TRUE(differs);
}

TEST(ImuModel, InitialBiasesAppearInTheFirstSample) {
  ImuOptions o;
  const Eigen::Vector3d bg(0.01, -0.02, 0.03), ba(0.1, 0.2, -0.3), g(0, 0, -3.721);
  ImuModel imu(o, g, 1, false, bg, ba);
  const ImuSample s = imu.measure(0.0, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(),
                                  Eigen::Vector3d::Zero());
  EXPECT_EQ(s.gyro, bg);
  EXPECT_NEAR((s.accel - (ba - g)).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace sirvio::sim

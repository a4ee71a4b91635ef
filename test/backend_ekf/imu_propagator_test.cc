#include "backend_ekf/imu_propagator.h"

#include <gtest/gtest.h>

#include "core/so3.h"
#include "test/backend_ekf/ekf_test_state.h"
#include "test/support/jacobian_check.h"

namespace sirvio::test {
namespace {

const Eigen::Vector3d kGravity(0.0, 0.0, -3.721);

TEST(ImuPropagatorTest, NoiseFreeConstantVelocityKeepsTheTrajectory) {
  NavState x;
  x.p_WI = Eigen::Vector3d(-5000.0, 0.0, 12000.0);
  x.v_WI = Eigen::Vector3d(50.0, -3.0, -56.0);
  x.q_WI = nadir() * so3::ExpQuaternion(Eigen::Vector3d(0.0, 0.0, 0.4));
  x.b_a = Eigen::Vector3d(0.01, -0.02, 0.005);
  x.b_g = Eigen::Vector3d(1e-3, 2e-3, -1e-3);
  const NavState x0 = x;
  ImuSample s;
  s.gyro = x.b_g;  // no rotation
  s.accel = x.q_WI.inverse() * (-kGravity) + x.b_a;
  for (int k = 0; k < 200 * 60; ++k) x = propagateImu(x, s, 0.005, kGravity, ImuOptions{}).state;
  EXPECT_NEAR(x.t, 60.0, 1e-9);
  EXPECT_LT((x.p_WI - (x0.p_WI + 60.0 * x0.v_WI)).norm(), 1e-6);
  EXPECT_LT((x.v_WI - x0.v_WI).norm(), 1e-9);
  EXPECT_LT(so3::minus(x.q_WI, x0.q_WI).norm(), 1e-12);
}

TEST(ImuPropagatorTest, TransitionIsTheNumericJacobianOfTheStep) {
  NavState x;
  x.p_WI = Eigen::Vector3d(1.0, 2.0, 100.0);
  x.v_WI = Eigen::Vector3d(5.0, -1.0, 2.0);
  x.q_WI = so3::ExpQuaternion(Eigen::Vector3d(0.3, -0.2, 1.0));
  x.b_g = Eigen::Vector3d(0.01, -0.02, 0.03);
  x.b_a = Eigen::Vector3d(0.1, 0.2, -0.1);
  ImuSample s;
  s.gyro = Eigen::Vector3d(0.5, -0.3, 0.8);
  s.accel = Eigen::Vector3d(1.0, -2.0, 4.0);
  const double dt = 0.01;
  const ImuStep step = propagateImu(x, s, dt, kGravity, ImuOptions{});
  auto f = [&](const Eigen::VectorXd& d) {
    const NavState z = propagateImu(perturbedNav(x, d), s, dt, kGravity, ImuOptions{}).state;
    Eigen::VectorXd e(15);
    e << z.p_WI - step.state.p_WI, z.v_WI - step.state.v_WI, so3::minus(z.q_WI, step.state.q_WI),
        z.b_g - step.state.b_g, z.b_a - step.state.b_a;
    return e;
  };
  expectJacobianNear(Eigen::MatrixXd(step.Phi), f, 15, 1e-7, 1e-5);
}

TEST(ImuPropagatorTest, NoiseGrowsWithTheDensities) {
  ImuOptions noise;
  const ImuStep step = propagateImu(NavState{}, ImuSample{}, 0.005, kGravity, noise);
  const double sa = noise.accel_noise_density, sg = noise.gyro_noise_density;
  EXPECT_NEAR(step.Qd(3, 3), sa * sa * 0.005, 1e-18);
  EXPECT_NEAR(step.Qd(6, 6), sg * sg * 0.005, 1e-18);
  EXPECT_NEAR(step.Qd(0, 3), sa * sa * 0.005 * 0.005 / 2.0, 1e-20);
  EXPECT_GT(Eigen::LLT<Matrix15>(step.Qd).info() == Eigen::Success, 0);
}

}  // namespace
}  // namespace sirvio::test

#include "frontend/frame_inputs.h"

#include <gtest/gtest.h>

#include "core/so3.h"

namespace sirvio {
namespace {

TEST(FrameInputs, PicksTheNearestRangeWithinTolerance) {
  FrameInputs in(SensorOptions{}, 0.005);
  in.addRange({0.998, 100.0});
  in.addRange({1.003, 101.0});
  in.addRange({1.2, 102.0});
  auto r = in.takeRangeAt(1.0);
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->range, 100.0);
  EXPECT_FALSE(in.takeRangeAt(1.1));  // 1.2 is 0.1 s away
  r = in.takeRangeAt(1.2);
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->range, 102.0);
  EXPECT_FALSE(in.takeRangeAt(1.3));
}

TEST(FrameInputs, IntegratesTheGyroIntoTheCameraFrame) {
  SensorOptions sensors;
  // Camera axes turned against the IMU's: a rotation about I's x is one about C's y.
  Eigen::Matrix3d R_IC;
  R_IC << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  sensors.camera.T_IC.linear() = R_IC;
  FrameInputs in(sensors);
  const Eigen::Vector3d w(0.3, -0.1, 0.2);
  for (int k = 0; k <= 200; ++k) in.addImu(ImuSample{0.005 * k, w, Eigen::Vector3d::Zero()});
  EXPECT_FALSE(in.takeRotationSincePrevious(0.1));  // first image
  const auto R = in.takeRotationSincePrevious(0.35);
  ASSERT_TRUE(R);
  const Eigen::Matrix3d expected = R_IC.transpose() * so3::Exp(w * 0.25) * R_IC;
  EXPECT_LT((R->toRotationMatrix() - expected).norm(), 1e-12);
  // Beyond the gyro's last sample: no guess.
  EXPECT_FALSE(in.takeRotationSincePrevious(2.0));
}

}  // namespace
}  // namespace sirvio

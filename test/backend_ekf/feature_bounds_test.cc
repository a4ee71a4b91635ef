#include "backend_ekf/feature_bounds.h"

#include <gtest/gtest.h>

#include <set>

#include "backend_ekf/clone_window.h"
#include "test/backend_ekf/ekf_test_state.h"

// Which SLAM features leave the state after an update (docs/ekf.md, "Divergence and dropped
// features"), and the range feature's creation clone found by time.
namespace sirvio::test {
namespace {

std::set<uint64_t> ids(const std::vector<OutOfBoundsFeature>& v) {
  std::set<uint64_t> out;
  for (const auto& f : v) out.insert(f.track_id);
  return out;
}

TEST(FeatureBoundsTest, FlagsInverseDepthOutsideTheBoundsAndPointsBehindTheCamera) {
  const Eigen::Isometry3d T_IC = Eigen::Isometry3d::Identity();
  EkfState s = testState(4, 3, T_IC);
  const int64_t newest = 200000000;
  EXPECT_TRUE(featuresOutOfBounds(s, newest, T_IC, 1e-6, 10.0).empty());

  // Feature 100 at ρ < min_rho, 101 closer than 1/max_rho, 102 moved behind the newest camera
  // (its anchor, clone 0, sees it in front: ρ > 0 but the point lies above the IMU).
  Eigen::VectorXd d = Eigen::VectorXd::Zero(s.dim());
  d(s.feature(100)->index + 2) = -s.feature(100)->f.rho - 1e-4;
  d(s.feature(101)->index + 2) = 20.0 - s.feature(101)->f.rho;
  s.plus(d);
  EXPECT_EQ(ids(featuresOutOfBounds(s, newest, T_IC, 1e-6, 10.0)),
            (std::set<uint64_t>{100, 101}));

  // A point 0.5 m in front of anchor clone 0 is behind clone 2, 20 m further on.
  FeatureBlock f;
  f.track_id = 500;
  f.anchor_ns = 0;
  f.f = InverseDepthFeature(0.0, 0.0, 2.0);
  Eigen::Isometry3d T_WI2 = s.clone(newest)->T_WI;
  T_WI2.translation() = s.clone(0)->T_WI * Eigen::Vector3d(0, 0, 10.0);  // past the point
  EkfState moved = s;
  Eigen::VectorXd dp = Eigen::VectorXd::Zero(moved.dim());
  dp.segment<3>(moved.clone(newest)->index) =
      T_WI2.translation() - moved.clone(newest)->T_WI.translation();
  moved.plus(dp);
  moved.addFeature(f, Eigen::MatrixXd::Zero(3, moved.dim()), Eigen::Matrix3d::Identity() * 1e-6);
  const auto out = featuresOutOfBounds(moved, newest, T_IC, 1e-6, 10.0);
  EXPECT_EQ(ids(out), (std::set<uint64_t>{100, 101, 500}));
  for (const auto& o : out) {
    if (o.track_id == 500) {
      EXPECT_NE(o.reason.find("behind"), std::string::npos);
    }
  }
}

TEST(CloneImagesBackTest, FindsTheCreationCloneByTimeDespiteAMissingImage) {
  // Clones at 10 Hz with the image at 0.3 s missing (refused: no clone).
  EkfState s;
  s.reset(NavState{}, Matrix15::Identity());
  for (int k : {0, 1, 2, 4, 5, 6}) s.addClone(static_cast<int64_t>(k) * 100000000);
  const int64_t now = 600000000;
  // 5 images back from 0.6 s is 0.1 s (counting clones back would give 0.0 s).
  ASSERT_NE(cloneImagesBack(s, now, 5, 10.0), nullptr);
  EXPECT_EQ(cloneImagesBack(s, now, 5, 10.0)->t_ns, 100000000);
  EXPECT_EQ(cloneImagesBack(s, now, 0, 10.0)->t_ns, now);
  EXPECT_EQ(cloneImagesBack(s, now, 3, 10.0), nullptr);  // the refused image at 0.3 s
  EXPECT_EQ(cloneImagesBack(s, now, 7, 10.0), nullptr);  // before the window
  // Stamps jittered by less than half a period still match.
  EXPECT_EQ(cloneImagesBack(s, now + 20000000, 2, 10.0)->t_ns, 400000000);
}

}  // namespace
}  // namespace sirvio::test

#include "backend_ekf/ekf_options.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace sirvio {
namespace {

EkfOptions read(const std::string& yaml) {
  EkfOptions o;
  ConfigFile::fromString(yaml, "test.yaml").read("ekf", o);
  return o;
}

TEST(EkfOptionsTest, DefaultsAreThePapers) {
  const EkfOptions o;
  EXPECT_EQ(o.n_poses_max, 10);
  EXPECT_EQ(o.n_slam_features_max, 15);
  EXPECT_EQ(o.min_track_length, 10);
  EXPECT_EQ(o.iekf_iter, 1);
  EXPECT_DOUBLE_EQ(o.chi2_probability, 0.999);
  EXPECT_DOUBLE_EQ(o.facet_chi2_probability, 0.95);
  EXPECT_EQ(o.effectiveDepthInit(), "lrf_plane");
  EkfOptions none;
  none.lrf_mode = "none";
  EXPECT_EQ(none.effectiveDepthInit(), "pose_prior");
  none.depth_init = "constant";
  EXPECT_EQ(none.effectiveDepthInit(), "constant");
}

TEST(EkfOptionsTest, ReadsAndRejects) {
  const EkfOptions o = read("ekf:\n  lrf_mode: facet\n  n_poses_max: 12\n  iekf_iter: 2\n");
  EXPECT_EQ(o.lrf_mode, "facet");
  EXPECT_EQ(o.n_poses_max, 12);
  EXPECT_EQ(o.iekf_iter, 2);
  EXPECT_THROW(read("ekf:\n  n_pose_max: 12\n"), Error);  // misspelt key
  EXPECT_THROW(read("ekf:\n  lrf_mode: laser\n"), Error);
  EXPECT_THROW(read("ekf:\n  depth_init: ground\n"), Error);
  EXPECT_THROW(read("ekf:\n  chi2_probability: 1.0\n"), Error);
  EXPECT_THROW(read("ekf:\n  n_poses_max: 1\n"), Error);
}

TEST(EkfOptionsTest, PrintedConfigReadsBack) {
  EkfOptions o;
  o.lrf_mode = "none";
  o.rho0 = 0.002;
  o.ground_height_W = -12.5;
  const EkfOptions back = read(printConfig("ekf", o));
  EXPECT_EQ(back.lrf_mode, "none");
  EXPECT_DOUBLE_EQ(back.rho0, 0.002);
  EXPECT_DOUBLE_EQ(back.ground_height_W, -12.5);
}

}  // namespace
}  // namespace sirvio

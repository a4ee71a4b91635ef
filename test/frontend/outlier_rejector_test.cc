#include "frontend/outlier_rejector.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace sirvio {
namespace {

struct Scene {
  std::vector<Eigen::Vector2d> prev, curr;
  std::vector<bool> outlier;
  std::vector<double> epipolar_px;  // true distance of each current point to its epipolar line
  Eigen::Quaterniond R_prev_curr;
};

// Points 8–30 m in front of the previous camera; the current camera moved by t_prev_curr and
// turned by R_prev_curr. Inliers get 0.05 px noise, outliers a 1.5–8 px displacement.
Scene makeScene(const PinholeCamera& cam, const Eigen::Vector3d& t_prev_curr,
                const Eigen::Quaterniond& R_prev_curr, int n, double outlier_rate,
                uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), depth(8.0, 30.0), jump(1.5, 8.0),
      angle(0.0, 2 * M_PI);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::bernoulli_distribution is_out(outlier_rate);
  Scene s;
  s.R_prev_curr = R_prev_curr;
  const Eigen::Matrix3d R = R_prev_curr.toRotationMatrix();
  const Eigen::Vector3d t_c = -R.transpose() * t_prev_curr;  // previous centre, current frame
  while (static_cast<int>(s.prev.size()) < n) {
    const Eigen::Vector2d xy(0.8 * u(rng), 0.6 * u(rng));
    const Eigen::Vector3d X_p = Eigen::Vector3d(xy.x(), xy.y(), 1.0) * depth(rng);
    const Eigen::Vector3d X_c = R.transpose() * (X_p - t_prev_curr);
    if (X_c.z() < 1.0) continue;
    Eigen::Vector2d uv_c = cam.normalizedToPixel(X_c.hnormalized());
    if (!cam.isInImage(uv_c, 20)) continue;
    const bool out = is_out(rng);
    if (out) {
      const double a = angle(rng), d = jump(rng);
      uv_c += d * Eigen::Vector2d(std::cos(a), std::sin(a));
    } else {
      uv_c += Eigen::Vector2d(noise(rng), noise(rng));
    }
    const Eigen::Vector2d xy_c = cam.pixelToNormalized(uv_c);
    const Eigen::Vector3d line = t_c.cross(R.transpose() * xy.homogeneous());
    s.epipolar_px.push_back(std::abs(line.dot(xy_c.homogeneous())) /
                            std::hypot(line.x(), line.y()) * cam.fx());
    s.prev.push_back(cam.pixelToNormalized(cam.normalizedToPixel(xy)));
    s.curr.push_back(xy_c);
    s.outlier.push_back(out);
  }
  return s;
}

void expectRejected(const Scene& s, const std::vector<bool>& keep) {
  ASSERT_EQ(keep.size(), s.prev.size());
  int inliers = 0, inliers_kept = 0, detectable = 0;
  for (size_t i = 0; i < keep.size(); ++i) {
    if (!s.outlier[i]) {
      ++inliers;
      inliers_kept += keep[i];
    } else if (s.epipolar_px[i] > 1.0) {
      ++detectable;
      EXPECT_FALSE(keep[i]) << "outlier " << i << " at " << s.epipolar_px[i] << " px kept";
    }
  }
  EXPECT_GT(detectable, 10);
  EXPECT_GE(inliers_kept, 0.95 * inliers);
}

const PinholeCamera kCamera = PinholeCamera::fromHorizontalFov(640, 480, M_PI / 2);

TEST(OutlierRejector, FundamentalRansacRejectsInjectedOutliers) {
  FrontendOptions options;
  OutlierRejector rejector(options, kCamera);
  const Eigen::Quaterniond R(Eigen::AngleAxisd(0.03, Eigen::Vector3d(0.2, 1, 0.1).normalized()));
  const Scene s = makeScene(kCamera, Eigen::Vector3d(0.8, 0.1, 0.3), R, 150, 0.2, 7);
  expectRejected(s, rejector.inliers(s.prev, s.curr));
}

TEST(OutlierRejector, RotationAidedRansacRejectsInjectedOutliers) {
  FrontendOptions options;
  OutlierRejector rejector(options, kCamera);
  const Eigen::Quaterniond R(Eigen::AngleAxisd(0.05, Eigen::Vector3d(1, 0.3, -0.2).normalized()));
  for (const Eigen::Vector3d& t :
       {Eigen::Vector3d(0.8, 0.1, 0.3), Eigen::Vector3d(0.0, 0.0, -1.0) /* descent */}) {
    const Scene s = makeScene(kCamera, t, R, 150, 0.2, 8);
    expectRejected(s, rejector.inliers(s.prev, s.curr, R));
  }
}

TEST(OutlierRejector, PureRotationKeepsEveryInlier) {
  FrontendOptions options;
  OutlierRejector rejector(options, kCamera);
  const Eigen::Quaterniond R(Eigen::AngleAxisd(0.04, Eigen::Vector3d::UnitY()));
  const Scene s = makeScene(kCamera, Eigen::Vector3d::Zero(), R, 100, 0.0, 9);
  const auto keep = rejector.inliers(s.prev, s.curr, R);
  EXPECT_EQ(std::count(keep.begin(), keep.end(), true), 100);
}

TEST(OutlierRejector, TooFewPointsKeepsAll) {
  FrontendOptions options;
  OutlierRejector rejector(options, kCamera);
  const Scene s = makeScene(kCamera, Eigen::Vector3d(1, 0, 0), Eigen::Quaterniond::Identity(), 7,
                            0.5, 10);
  const auto keep = rejector.inliers(s.prev, s.curr);
  EXPECT_EQ(std::count(keep.begin(), keep.end(), true), 7);
  EXPECT_TRUE(rejector.inliers({}, {}).empty());
}

}  // namespace
}  // namespace sirvio

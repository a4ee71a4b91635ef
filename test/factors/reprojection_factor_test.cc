#include "factors/reprojection_factor.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "test/factors/visual_test_scene.h"

namespace sirvio {
namespace {

using test::perturb;
using test::uniform;

enum class Case { kGeneric, kTinyRotation, kImageBorder, kFarPoint, kAtInfinity, kSameFrame };
constexpr Case kAllCases[] = {Case::kGeneric,  Case::kTinyRotation, Case::kImageBorder,
                              Case::kFarPoint, Case::kAtInfinity,   Case::kSameFrame};

const char* name(Case c) {
  switch (c) {
    case Case::kGeneric: return "generic";
    case Case::kTinyRotation: return "tiny rotations";
    case Case::kImageBorder: return "image border";
    case Case::kFarPoint: return "far point";
    case Case::kAtInfinity: return "rho = 0";
    case Case::kSameFrame: return "j = a";
  }
  return "";
}

// One feature of a descent: anchor and observing IMU poses a few seconds apart on a
// constant-velocity descent (v_z = −56 m/s, up to 45 m/s sideways), a noise-free observation.
struct Scene {
  Eigen::Isometry3d T_IC, T_WIa, T_WIj;
  InverseDepthFeature f;
  Eigen::Vector2d z;  // normalized coordinates in camera j, noise-free
};

// The direct projection of the feature into camera j, through its world point (or, for
// ρ = 0, through its direction), for comparison with the model's ρ-scaled form.
bool projectDirect(const Scene& s, Eigen::Vector2d* z) {
  const Eigen::Isometry3d T_CjW = cameraPose(s.T_WIj, s.T_IC).inverse();
  Eigen::Vector3d p;
  if (s.f.rho == 0.0) {
    p = T_CjW.linear() * cameraPose(s.T_WIa, s.T_IC).linear() * s.f.bearing();
  } else {
    p = T_CjW * featureWorldPoint(s.f, s.T_WIa, s.T_IC);
  }
  if (p.z() <= 0.0) return false;
  *z = p.head<2>() / p.z();
  return true;
}

Scene makeScene(std::mt19937_64& rng, Case c) {
  for (int draw = 0; draw < test::kMaxSceneDraws; ++draw) {
    Scene s;
    const double altitude = uniform(rng, 200, 12000);
    s.T_IC = test::randomExtrinsics(rng);
    s.T_WIa = test::randomImuPose(rng, altitude, 0.3);
    const double dt = uniform(rng, 0.1, 5.0);
    const Eigen::Vector3d v(uniform(rng, -45, 45), uniform(rng, -45, 45), -56.0);
    s.T_WIj = test::makePose(s.T_WIa.linear() * test::randomRotation(rng, 0.1),
                             s.T_WIa.translation() + v * dt);
    if (c == Case::kTinyRotation) {
      s.T_IC.linear() = test::nadirCameraInImu() * so3::Exp(test::randomVector(rng, 1e-9));
      s.T_WIa.linear() = so3::Exp(test::randomVector(rng, 1e-8));
      s.T_WIj.linear() = so3::Exp(test::randomVector(rng, 1e-8));
    }
    if (c == Case::kSameFrame) s.T_WIj = s.T_WIa;
    const double depth = c == Case::kFarPoint ? uniform(rng, 1e5, 1e7)
                                              : altitude * uniform(rng, 0.8, 1.5);
    s.f = InverseDepthFeature(uniform(rng, -0.95, 0.95), uniform(rng, -0.72, 0.72), 1.0 / depth);
    if (c == Case::kAtInfinity) s.f.rho = 0.0;
    if (c == Case::kImageBorder) {
      // A point on the border of camera j's image (90° × 74° field of view), anchored in a.
      const Eigen::Vector3d z_border(uniform(rng, 0, 1) < 0.5 ? 0.999 : -0.999,
                                     uniform(rng, -0.749, 0.749), 1.0);
      const Eigen::Vector3d p_W = cameraPose(s.T_WIj, s.T_IC) * (z_border * depth);
      if ((cameraPose(s.T_WIa, s.T_IC).inverse() * p_W).z() <= 0.0) continue;
      s.f = featureFromWorldPoint(p_W, s.T_WIa, s.T_IC);
    }
    if (projectDirect(s, &s.z)) return s;
  }
  throw std::runtime_error(std::string("no usable reprojection scene in kMaxSceneDraws draws: ") +
                           name(c));
}

TEST(ReprojectionFactor, ResidualIsZeroAtTheTruthAndMatchesDirectProjection) {
  std::mt19937_64 rng(21);
  for (Case c : kAllCases) {
    for (int trial = 0; trial < 20; ++trial) {
      const Scene s = makeScene(rng, c);
      Eigen::Vector2d r;
      ASSERT_TRUE(reprojectionResidual(s.z, s.f, s.T_WIa, s.T_WIj, s.T_IC, &r)) << name(c);
      EXPECT_LT(r.norm(), 1e-12) << name(c);
      // Against a measurement that is off by a known amount, the residual is that amount.
      const Eigen::Vector2d offset(3e-3, -2e-3);
      ASSERT_TRUE(reprojectionResidual(s.z + offset, s.f, s.T_WIa, s.T_WIj, s.T_IC, &r));
      EXPECT_LT((r - offset).norm(), 1e-12) << name(c);
    }
  }
}

// Every Jacobian against central differences, ≥ 20 random states per case. Columns are scaled
// (test::scaledJacobianNear) so the check is relative for each: translations by the depth,
// ρ by itself.
TEST(ReprojectionFactor, JacobiansMatchCentralDifferences) {
  std::mt19937_64 rng(22);
  for (Case c : kAllCases) {
    for (int trial = 0; trial < 24; ++trial) {
      const Scene s = makeScene(rng, c);
      Matrix26 J_a, J_j, J_x;
      Matrix23 J_f;
      Eigen::Vector2d r;
      ASSERT_TRUE(reprojectionResidual(s.z, s.f, s.T_WIa, s.T_WIj, s.T_IC, &r, &J_a, &J_j,
                                       &J_f, &J_x));
      auto residual = [&](const InverseDepthFeature& f, const Eigen::Isometry3d& T_WIa,
                          const Eigen::Isometry3d& T_WIj, const Eigen::Isometry3d& T_IC) {
        Eigen::Vector2d out = Eigen::Vector2d::Constant(1e9);
        EXPECT_TRUE(reprojectionResidual(s.z, f, T_WIa, T_WIj, T_IC, &out));
        return Eigen::VectorXd(out);
      };
      const double depth = s.f.rho > 0.0 ? 1.0 / s.f.rho : 1.0;
      Eigen::VectorXd pose_scales(6);
      pose_scales << depth, depth, depth, 1.0, 1.0, 1.0;
      const Eigen::Vector3d feature_scales(1.0, 1.0, s.f.rho > 0.0 ? s.f.rho : 1e-6);

      EXPECT_TRUE(test::scaledJacobianNear(
          J_a, [&](const Eigen::VectorXd& d) { return residual(s.f, perturb(s.T_WIa, d), s.T_WIj, s.T_IC); },
          pose_scales))
          << name(c);
      EXPECT_TRUE(test::scaledJacobianNear(
          J_j, [&](const Eigen::VectorXd& d) { return residual(s.f, s.T_WIa, perturb(s.T_WIj, d), s.T_IC); },
          pose_scales))
          << name(c);
      EXPECT_TRUE(test::scaledJacobianNear(
          J_x, [&](const Eigen::VectorXd& d) { return residual(s.f, s.T_WIa, s.T_WIj, perturb(s.T_IC, d)); },
          pose_scales))
          << name(c);
      if (s.f.rho > 0.0) {
        EXPECT_TRUE(test::scaledJacobianNear(
            J_f,
            [&](const Eigen::VectorXd& d) {
              return residual(InverseDepthFeature(s.f.vector() + d), s.T_WIa, s.T_WIj, s.T_IC);
            },
            feature_scales))
            << name(c);
      } else {
        // At ρ = 0 the model is one-sided in ρ (ρ < 0 is refused); (α, β) are checked
        // centrally and ∂r/∂ρ one-sidedly, which is exact because h is affine in ρ.
        EXPECT_TRUE(test::scaledJacobianNear(
            J_f.leftCols<2>(),
            [&](const Eigen::VectorXd& d) {
              return residual(InverseDepthFeature(s.f.alpha + d[0], s.f.beta + d[1], 0.0),
                              s.T_WIa, s.T_WIj, s.T_IC);
            },
            Eigen::Vector2d(1.0, 1.0)));
        const double step = 1e-9;
        const Eigen::VectorXd forward =
            (residual(InverseDepthFeature(s.f.alpha, s.f.beta, step), s.T_WIa, s.T_WIj, s.T_IC) -
             residual(s.f, s.T_WIa, s.T_WIj, s.T_IC)) / step;
        EXPECT_LT((forward - J_f.col(2)).norm(), 1e-5 * std::max(1.0, J_f.col(2).norm()));
      }
    }
  }
}

// j = a: the residual is z − (α, β) whatever ρ and T_IC; moving both poses together changes
// nothing, so J_anchor + J_observer = 0, and ∂r/∂ρ = ∂r/∂T_IC = 0.
TEST(ReprojectionFactor, SameFrameDependsOnlyOnAlphaBeta) {
  std::mt19937_64 rng(23);
  for (int trial = 0; trial < 30; ++trial) {
    const Scene s = makeScene(rng, Case::kSameFrame);
    Matrix26 J_a, J_j, J_x;
    Matrix23 J_f, J_anchor_only;
    Eigen::Vector2d r;
    const Eigen::Vector2d z = s.z + Eigen::Vector2d(0.01, -0.02);
    ASSERT_TRUE(reprojectionResidual(z, s.f, s.T_WIa, s.T_WIj, s.T_IC, &r, &J_a, &J_j, &J_f, &J_x));
    EXPECT_LT((r - (z - Eigen::Vector2d(s.f.alpha, s.f.beta))).norm(), 1e-14);
    EXPECT_LT((J_a + J_j).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT(J_f.col(2).norm(), 1e-12);
    EXPECT_LT(J_x.cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((J_f.leftCols<2>() + Eigen::Matrix2d::Identity()).norm(), 1e-13);
    for (double rho : {0.0, 1e-7, 1e-3, 1.0}) {
      Eigen::Vector2d r_rho;
      ASSERT_TRUE(reprojectionResidual(z, InverseDepthFeature(s.f.alpha, s.f.beta, rho), s.T_WIa,
                                       s.T_WIa, s.T_IC, &r_rho));
      EXPECT_LT((r_rho - r).norm(), 1e-14);
    }
    const Eigen::Vector2d r_anchor = anchorReprojectionResidual(z, s.f, &J_anchor_only);
    EXPECT_LT((r_anchor - r).norm(), 1e-14);
    EXPECT_LT((J_anchor_only - J_f).norm(), 1e-12);
  }
}

TEST(ReprojectionFactor, FlagsPointsBehindTheCamera) {
  std::mt19937_64 rng(24);
  const Eigen::Isometry3d T_IC = test::randomExtrinsics(rng);
  const Eigen::Isometry3d T_WIa = test::randomImuPose(rng, 1000.0, 0.1);
  const InverseDepthFeature f(0.1, 0.2, 1.0 / 900.0);
  const Eigen::Vector3d p_W = featureWorldPoint(f, T_WIa, T_IC);
  Eigen::Vector2d r(7.0, 7.0);
  // Camera j below the point, still looking down: the point is behind it.
  const Eigen::Isometry3d T_WIj =
      test::makePose(T_WIa.linear(), p_W - Eigen::Vector3d(0.0, 0.0, 50.0));
  EXPECT_FALSE(reprojectionResidual(Eigen::Vector2d::Zero(), f, T_WIa, T_WIj, T_IC, &r));
  EXPECT_EQ(r, Eigen::Vector2d(7.0, 7.0));  // untouched
  // Camera j above it again: valid.
  const Eigen::Isometry3d T_WIj_above =
      test::makePose(T_WIa.linear(), p_W + Eigen::Vector3d(10.0, 0.0, 50.0));
  EXPECT_TRUE(reprojectionResidual(Eigen::Vector2d::Zero(), f, T_WIa, T_WIj_above, T_IC, &r));
  // ρ < 0 puts the point behind its own anchor.
  EXPECT_FALSE(reprojectionResidual(Eigen::Vector2d::Zero(), InverseDepthFeature(0.1, 0.2, -1e-3),
                                    T_WIa, T_WIj_above, T_IC, &r));
  // The Ceres wrapper refuses the same states.
  std::vector<double> a = test::poseBlock(T_WIa), j = test::poseBlock(T_WIj);
  double feature[3] = {f.alpha, f.beta, f.rho};
  const ReprojectionCostFunction cost(Eigen::Vector2d::Zero(), 1e-3, T_IC);
  const double* params[] = {a.data(), j.data(), feature};
  double residual[2];
  EXPECT_FALSE(cost.Evaluate(params, residual, nullptr));
}

TEST(ReprojectionFactor, CeresWrappersAreWhitenedAndPassGradientChecker) {
  std::mt19937_64 rng(25);
  const double sigma = normalizedSigma(1.0, 320.0);
  EXPECT_DOUBLE_EQ(sigma, 1.0 / 320.0);
  // Far points (ρ < 1e-5) are left to the model's scaled Jacobian test: the checker's steps
  // on ρ cannot be made relative to ρ itself.
  for (Case c : {Case::kGeneric, Case::kTinyRotation, Case::kImageBorder}) {
    for (int trial = 0; trial < 5; ++trial) {
      const Scene s = makeScene(rng, c);
      const Eigen::Vector2d z = s.z + Eigen::Vector2d(2e-3, 1e-3);
      std::vector<double> a = test::poseBlock(s.T_WIa), j = test::poseBlock(s.T_WIj),
                          x = test::poseBlock(s.T_IC);
      double feature[3] = {s.f.alpha, s.f.beta, s.f.rho};

      const ReprojectionCostFunction cost(z, sigma, s.T_IC);
      double residual[2];
      const double* params[] = {a.data(), j.data(), feature};
      ASSERT_TRUE(cost.Evaluate(params, residual, nullptr));
      Eigen::Vector2d r;
      reprojectionResidual(z, s.f, s.T_WIa, s.T_WIj, s.T_IC, &r);
      EXPECT_LT((Eigen::Vector2d(residual[0], residual[1]) - r / sigma).norm(), 1e-9);
      EXPECT_TRUE(test::passesGradientChecker(cost, {a.data(), j.data(), feature},
                                              test::poseManifolds({true, true, false}),
                                              test::visualGradientCheck()))
          << name(c);

      const ReprojectionExtrinsicsCostFunction cost_x(z, sigma);
      EXPECT_TRUE(test::passesGradientChecker(cost_x, {a.data(), j.data(), feature, x.data()},
                                              test::poseManifolds({true, true, false, true}),
                                              test::visualGradientCheck()))
          << name(c);

      const AnchorReprojectionCostFunction cost_anchor(z, sigma);
      EXPECT_TRUE(test::passesGradientChecker(cost_anchor, {feature}, {nullptr},
                                              test::visualGradientCheck()));
    }
  }
}

// End to end through Ceres: the poses of a descent held fixed, a feature started 30% off in
// depth and 0.01 off in (α, β) converges to the truth from noise-free observations.
TEST(ReprojectionFactor, CeresRecoversAFeatureFromFixedPoses) {
  std::mt19937_64 rng(26);
  const Eigen::Isometry3d T_IC = test::randomExtrinsics(rng);
  std::vector<Eigen::Isometry3d> poses;
  const Eigen::Isometry3d T_WI0 = test::randomImuPose(rng, 2000.0, 0.05);
  for (int k = 0; k < 10; ++k) {
    poses.push_back(test::makePose(T_WI0.linear() * test::randomRotation(rng, 0.02),
                                   T_WI0.translation() + Eigen::Vector3d(30.0, -20.0, -56.0) * k));
  }
  const InverseDepthFeature truth(0.2, -0.3, 1.0 / 2100.0);
  const Eigen::Vector3d p_W = featureWorldPoint(truth, poses[0], T_IC);

  std::vector<std::vector<double>> blocks;
  for (const auto& T : poses) blocks.push_back(test::poseBlock(T));
  double feature[3] = {truth.alpha + 0.01, truth.beta - 0.01, truth.rho * 1.3};
  const double sigma = normalizedSigma(1.0, 320.0);
  ceres::Problem problem;
  for (auto& b : blocks) problem.AddParameterBlock(b.data(), 7, new PoseManifold);
  const Eigen::Vector3d b0 = cameraPose(poses[0], T_IC).inverse() * p_W;
  problem.AddResidualBlock(new AnchorReprojectionCostFunction(b0.head<2>() / b0.z(), sigma),
                           nullptr, feature);
  for (size_t k = 1; k < poses.size(); ++k) {
    const Eigen::Vector3d p_C = cameraPose(poses[k], T_IC).inverse() * p_W;
    problem.AddResidualBlock(new ReprojectionCostFunction(p_C.head<2>() / p_C.z(), sigma, T_IC),
                             nullptr, blocks[0].data(), blocks[k].data(), feature);
  }
  for (auto& b : blocks) problem.SetParameterBlockConstant(b.data());
  ceres::Solver::Options options;
  options.max_num_iterations = 50;
  options.function_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  EXPECT_NEAR(feature[0], truth.alpha, 1e-9);
  EXPECT_NEAR(feature[1], truth.beta, 1e-9);
  EXPECT_NEAR(feature[2] / truth.rho, 1.0, 1e-7) << summary.BriefReport();
}

}  // namespace
}  // namespace sirvio

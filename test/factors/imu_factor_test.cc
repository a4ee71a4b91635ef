#include "factors/imu_factor.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "core/so3.h"
#include "factors/pose_manifold.h"
#include "test/factors/imu_motion.h"
#include "test/support/gradient_check.h"
#include "test/support/jacobian_check.h"

namespace sirvio {
namespace {

using test::ConstantRateMotion;

std::shared_ptr<ImuPreintegration> preintegrateMotion(const ConstantRateMotion& m, double t0,
                                                      double t1, const Eigen::Vector3d& bg_lin,
                                                      const Eigen::Vector3d& ba_lin) {
  auto pre = std::make_shared<ImuPreintegration>(ImuOptions(), m.g_W, bg_lin, ba_lin);
  pre->integrate(m.samples(t0, t1, 200.0), t0, t1);
  return pre;
}

NavState perturb(const NavState& s, std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  auto r3 = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)); };
  NavState out = s;
  out.p_WI += 10.0 * r3();
  out.v_WI += r3();
  out.q_WI = so3::plus(s.q_WI, 0.1 * r3());
  out.b_g += 0.01 * r3();
  out.b_a += 0.1 * r3();
  return out;
}

// Applies a tangent perturbation to one block: pose [δp δθ] or speed-bias [δv δb_g δb_a].
NavState applyPose(NavState s, const Eigen::VectorXd& d) {
  s.p_WI += d.head<3>();
  s.q_WI = so3::plus(s.q_WI, d.tail<3>());
  return s;
}
NavState applySpeedBias(NavState s, const Eigen::VectorXd& d) {
  s.v_WI += d.segment<3>(0);
  s.b_g += d.segment<3>(3);
  s.b_a += d.segment<3>(6);
  return s;
}

// Each residual is zero at the ground truth of a noise-free constant-rate descent, with the
// biases at, and away from, the linearization point (the latter through the first-order
// correction, exact here because the motion has a constant rate only to first order).
TEST(ImuFactor, ResidualIsZeroAtGroundTruth) {
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 20; ++trial) {
    const ConstantRateMotion m = ConstantRateMotion::random(rng, trial % 4 == 0 ? 1e-9 : 0.8);
    const double t0 = 1.0, t1 = 1.5;
    const auto pre = preintegrateMotion(m, t0, t1, m.b_g, m.b_a);
    const Vector15 r = imuResidual(*pre, m.at(t0), m.at(t1));
    EXPECT_LT(r.head<3>().norm(), test::kRoundOffRotation);
    EXPECT_LT(r.segment<3>(3).norm(), test::kRoundOffVelocity);
    EXPECT_LT(r.segment<3>(6).norm(), test::kRoundOffPosition);
    EXPECT_EQ(r.tail<6>().cwiseAbs().maxCoeff(), 0.0);  // constant biases: b_j − b_i is exact
    // The whitened cost is zero as well.
    ImuCostFunction cost(pre);
    double pose_i[7], sb_i[9], pose_j[7], sb_j[9];
    navStateToBlocks(m.at(t0), pose_i, sb_i);
    navStateToBlocks(m.at(t1), pose_j, sb_j);
    const double* params[4] = {pose_i, sb_i, pose_j, sb_j};
    Vector15 rw;
    ASSERT_TRUE(cost.Evaluate(params, rw.data(), nullptr));
    EXPECT_LT(rw.norm(), 1e-3);  // 1e-9 m against σ of ~1e-5 m
  }
}

// With noisy IMU data the whitened residual at the ground truth is noise-sized: its first
// nine rows (the biases are held constant here, so r_b = 0) have E‖W r‖² = 9.
TEST(ImuFactor, WhitenedResidualAtTruthIsChiSquare) {
  std::mt19937_64 rng(28);
  const ConstantRateMotion m = ConstantRateMotion::random(rng, 0.8);
  const ImuOptions imu;
  std::mt19937_64 gyro_rng(501), accel_rng(502);
  std::normal_distribution<double> n(0.0, 1.0);
  const int runs = 1000;
  double sum = 0.0;
  for (int run = 0; run < runs; ++run) {
    auto pre = std::make_shared<ImuPreintegration>(imu, m.g_W, m.b_g, m.b_a);
    for (const auto& s : m.samples(0.0, 0.095, 200.0)) {
      const double sg = imu.gyro_noise_density / std::sqrt(0.005);
      const double sa = imu.accel_noise_density / std::sqrt(0.005);
      pre->integrate(s.gyro + sg * Eigen::Vector3d(n(gyro_rng), n(gyro_rng), n(gyro_rng)),
                     s.accel + sa * Eigen::Vector3d(n(accel_rng), n(accel_rng), n(accel_rng)),
                     0.005);
    }
    const Vector15 r = imuResidual(*pre, m.at(0.0), m.at(0.1));
    const Vector15 w = pre->residualSqrtInformation() * r;
    sum += w.head<9>().squaredNorm();
    EXPECT_LT(w.tail<6>().norm(), 1e-12);
  }
  // The mean of 1000 χ²(9) draws has σ = √(18/1000) ≈ 0.13.
  EXPECT_NEAR(sum / runs, 9.0, 0.5);
  std::cout << "[ info     ] mean whitened squared residual " << sum / runs << " (expect 9)\n";
}

// A small bias offset from the linearization point: the first-order correction keeps the
// residual at the second order of the offset.
TEST(ImuFactor, ResidualSmallWithCorrectedBias) {
  std::mt19937_64 rng(22);
  const ConstantRateMotion m = ConstantRateMotion::random(rng, 0.8);
  const Eigen::Vector3d dbg(0.002, -0.001, 0.0015), dba(0.02, 0.01, -0.03);
  const auto pre = preintegrateMotion(m, 0.0, 0.5, m.b_g + dbg, m.b_a + dba);
  const Vector15 r = imuResidual(*pre, m.at(0.0), m.at(0.5));
  const Vector15 r0 = imuResidual(*pre, [&] {
    NavState s = m.at(0.0);
    s.b_g += dbg;  // evaluated at the (wrong) linearization biases: first-order error
    s.b_a += dba;
    return s;
  }(), m.at(0.5));
  EXPECT_LT(r.head<9>().norm(), 1e-2 * r0.head<9>().norm());
}

TEST(ImuFactor, AnalyticJacobiansMatchCentralDifferences) {
  std::mt19937_64 rng(23);
  for (int trial = 0; trial < 24; ++trial) {
    // Tiny rotations in every third case: body rate, attitude and residual rotation.
    const bool tiny = trial % 3 == 0;
    ConstantRateMotion m = ConstantRateMotion::random(rng, tiny ? 1e-9 : 0.8);
    if (tiny) m.q0 = so3::ExpQuaternion(Eigen::Vector3d(1e-9, -2e-9, 3e-10));
    const auto pre = preintegrateMotion(m, 0.0, 0.1, m.b_g, m.b_a);
    const NavState si = tiny ? m.at(0.0) : perturb(m.at(0.0), rng, 1.0);
    NavState sj = tiny ? m.at(0.1) : perturb(m.at(0.1), rng, 1.0);
    if (tiny) sj.b_g += Eigen::Vector3d(1e-3, 0, -2e-3);
    Matrix15x6 Jpi, Jpj;
    Matrix15x9 Jsi, Jsj;
    imuResidual(*pre, si, sj, &Jpi, &Jsi, &Jpj, &Jsj);
    expectJacobianNear(Jpi, [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return imuResidual(*pre, applyPose(si, d), sj);
    }, 6, 1e-6);
    expectJacobianNear(Jsi, [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return imuResidual(*pre, applySpeedBias(si, d), sj);
    }, 9, 1e-6);
    expectJacobianNear(Jpj, [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return imuResidual(*pre, si, applyPose(sj, d));
    }, 6, 1e-6);
    expectJacobianNear(Jsj, [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return imuResidual(*pre, si, applySpeedBias(sj, d));
    }, 9, 1e-6);
  }
}

TEST(ImuFactor, JacobianPointersAreOptional) {
  std::mt19937_64 rng(24);
  const ConstantRateMotion m = ConstantRateMotion::random(rng);
  const auto pre = preintegrateMotion(m, 0.0, 0.1, m.b_g, m.b_a);
  const NavState si = perturb(m.at(0.0), rng, 1.0), sj = perturb(m.at(0.1), rng, 1.0);
  Matrix15x9 Jsj;
  const Vector15 r_all = imuResidual(*pre, si, sj);
  const Vector15 r_one = imuResidual(*pre, si, sj, nullptr, nullptr, nullptr, &Jsj);
  EXPECT_EQ(r_all, r_one);
  const Eigen::Matrix3d RiT = si.q_WI.toRotationMatrix().transpose();
  EXPECT_TRUE((Jsj.block<3, 3>(3, 0).isApprox(RiT, 1e-15)));
}

// ceres::GradientChecker through PoseManifold (test/support/gradient_check.h), its strict
// entry-wise verdict required at generic states; at tiny rotations round-off-sized entries of
// the whitened Jacobian fail it whatever the model, so there only the block-scaled check.
TEST(ImuCostFunction, PassesCeresGradientChecker) {
  std::mt19937_64 rng(25);
  const auto manifolds = test::poseManifolds({true, false, true, false});
  for (int trial = 0; trial < 20; ++trial) {
    const bool tiny = trial % 4 == 0;
    const ConstantRateMotion m = ConstantRateMotion::random(rng, tiny ? 1e-9 : 0.8);
    const auto pre = preintegrateMotion(m, 0.0, 0.1, m.b_g, m.b_a);
    const ImuCostFunction cost(pre);
    double pose_i[7], sb_i[9], pose_j[7], sb_j[9];
    navStateToBlocks(tiny ? m.at(0.0) : perturb(m.at(0.0), rng, 0.1), pose_i, sb_i);
    navStateToBlocks(tiny ? m.at(0.1) : perturb(m.at(0.1), rng, 0.1), pose_j, sb_j);
    test::GradientCheckOptions options;
    options.probe_precision = 1e-5;
    options.initial_step = 1e-4;
    options.strict = !tiny;
    EXPECT_TRUE(
        test::passesGradientChecker(cost, {pose_i, sb_i, pose_j, sb_j}, manifolds, options))
        << "trial " << trial;
  }
}

TEST(ImuCostFunction, RefusesAStalePreintegration) {
  std::mt19937_64 rng(26);
  const ConstantRateMotion m = ConstantRateMotion::random(rng);
  const auto pre = preintegrateMotion(m, 0.0, 0.1, m.b_g, m.b_a);
  const ImuCostFunction cost(pre);
  double pose_i[7], sb_i[9], pose_j[7], sb_j[9];
  navStateToBlocks(m.at(0.0), pose_i, sb_i);
  navStateToBlocks(m.at(0.1), pose_j, sb_j);
  const double* params[4] = {pose_i, sb_i, pose_j, sb_j};
  double r[15];
  EXPECT_TRUE(cost.Evaluate(params, r, nullptr));
  pre->repropagate(m.b_g + Eigen::Vector3d::Constant(0.1), m.b_a);
  EXPECT_FALSE(cost.Evaluate(params, r, nullptr));
}

// With pose i and speed-bias i held, Ceres recovers the state at j from a perturbed start:
// the manifold, the Jacobians and the weights work together.
TEST(ImuCostFunction, CeresRecoversTheStateAtJ) {
  std::mt19937_64 rng(27);
  for (int trial = 0; trial < 5; ++trial) {
    const ConstantRateMotion m = ConstantRateMotion::random(rng, 0.8);
    const auto pre = preintegrateMotion(m, 0.0, 0.5, m.b_g, m.b_a);
    double pose_i[7], sb_i[9], pose_j[7], sb_j[9];
    navStateToBlocks(m.at(0.0), pose_i, sb_i);
    navStateToBlocks(perturb(m.at(0.5), rng, 1.0), pose_j, sb_j);
    ceres::Problem::Options popt;
    popt.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    PoseManifold manifold;
    ceres::Problem problem(popt);
    problem.AddResidualBlock(new ImuCostFunction(pre), nullptr, pose_i, sb_i, pose_j, sb_j);
    problem.SetManifold(pose_i, &manifold);
    problem.SetManifold(pose_j, &manifold);
    problem.SetParameterBlockConstant(pose_i);
    problem.SetParameterBlockConstant(sb_i);
    ceres::Solver::Options sopt;
    sopt.max_num_iterations = 20;
    sopt.function_tolerance = 1e-16;
    sopt.gradient_tolerance = 1e-16;
    sopt.parameter_tolerance = 1e-16;
    ceres::Solver::Summary summary;
    ceres::Solve(sopt, &problem, &summary);
    const NavState truth = m.at(0.5);
    const NavState est = navStateFromBlocks(pose_j, sb_j);
    EXPECT_LT((est.p_WI - truth.p_WI).norm(), 1e-7) << summary.BriefReport();
    EXPECT_LT((est.v_WI - truth.v_WI).norm(), 1e-8);
    EXPECT_LT(so3::minus(est.q_WI, truth.q_WI).norm(), 1e-10);
    EXPECT_LT((est.b_g - truth.b_g).norm(), 1e-10);
    EXPECT_LT((est.b_a - truth.b_a).norm(), 1e-10);
  }
}

}  // namespace
}  // namespace sirvio

#include "factors/marginalization_prior.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <random>

#include "core/so3.h"
#include "factors/imu_factor.h"
#include "factors/pose_manifold.h"
#include "test/factors/imu_motion.h"
#include "test/support/gradient_check.h"
#include "test/support/jacobian_check.h"
#include "test/support/random.h"

namespace sirvio {
namespace {

using Pose7 = Eigen::Matrix<double, 7, 1>;

// r = A [x_0; x_1; ...] − z over Euclidean blocks: a linear-Gaussian measurement.
class LinearCost final : public ceres::CostFunction {
 public:
  LinearCost(std::vector<Eigen::MatrixXd> A, Eigen::VectorXd z)
      : A_(std::move(A)), z_(std::move(z)) {
    set_num_residuals(static_cast<int>(z_.size()));
    for (const auto& a : A_) mutable_parameter_block_sizes()->push_back(a.cols());
  }
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    Eigen::VectorXd r = -z_;
    for (size_t k = 0; k < A_.size(); ++k)
      r += A_[k] * Eigen::Map<const Eigen::VectorXd>(p[k], A_[k].cols());
    Eigen::Map<Eigen::VectorXd>(residuals, r.size()) = r;
    if (jacobians)
      for (size_t k = 0; k < A_.size(); ++k)
        if (jacobians[k])
          Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
              jacobians[k], r.size(), A_[k].cols()) = A_[k];
    return true;
  }

 private:
  std::vector<Eigen::MatrixXd> A_;
  Eigen::VectorXd z_;
};

struct LinearFactor {
  std::vector<int> blocks;
  std::shared_ptr<LinearCost> cost;
};

// Four 2-D blocks in a chain with a prior on block 0 and a loop 0-3, random but well posed.
std::vector<LinearFactor> randomChain(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  auto mat = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) M(i, j) = n(rng);
    return M;
  };
  std::vector<LinearFactor> f;
  f.push_back({{0}, std::make_shared<LinearCost>(std::vector<Eigen::MatrixXd>{mat(2, 2)},
                                                 mat(2, 1))});
  for (int k = 0; k < 3; ++k)
    f.push_back({{k, k + 1}, std::make_shared<LinearCost>(
                                 std::vector<Eigen::MatrixXd>{mat(3, 2), mat(3, 2)}, mat(3, 1))});
  f.push_back({{0, 3}, std::make_shared<LinearCost>(
                           std::vector<Eigen::MatrixXd>{mat(2, 2), mat(2, 2)}, mat(2, 1))});
  return f;
}

// Ceres solve and tangent-space covariance of `blocks` of a problem.
Eigen::MatrixXd covarianceOf(ceres::Problem& problem, const std::vector<const double*>& blocks) {
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance covariance(options);
  EXPECT_TRUE(covariance.Compute(blocks, &problem));
  int n = 0;
  for (const double* b : blocks) n += problem.ParameterBlockTangentSize(b);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> C(n, n);
  EXPECT_TRUE(covariance.GetCovarianceMatrixInTangentSpace(blocks, C.data()));
  return C;
}

void solve(ceres::Problem& problem) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 50;
  options.initial_trust_region_radius = 1e12;  // Gauss-Newton steps: exact on linear problems
  options.function_tolerance = 1e-15;
  options.gradient_tolerance = 1e-15;
  options.parameter_tolerance = 1e-15;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
}

// Marginalizing block 0 of a linear-Gaussian chain: the prior plus the factors that do not
// touch block 0 give the same estimate and covariance of blocks 1-3 as the whole problem.
TEST(MarginalizationPrior, LinearGaussianMarginalIsExact) {
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 10; ++trial) {
    const auto factors = randomChain(rng);
    // Whole problem.
    std::vector<Eigen::Vector2d> full(4, Eigen::Vector2d::Zero());
    ceres::Problem::Options popt;
    popt.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem whole(popt);
    for (const auto& f : factors) {
      std::vector<double*> ps;
      for (int b : f.blocks) ps.push_back(full[b].data());
      whole.AddResidualBlock(f.cost.get(), nullptr, ps);
    }
    solve(whole);
    const Eigen::MatrixXd C_full =
        covarianceOf(whole, {full[1].data(), full[2].data(), full[3].data()});

    // Marginalize block 0, linearized at an arbitrary point (the problem is linear).
    std::vector<Eigen::Vector2d> x(4);
    for (auto& v : x) v = test::uniformVector<2>(rng, 10.0);
    MarginalizationBuilder builder;
    for (int b = 0; b < 4; ++b) builder.addBlock(PriorBlock::euclidean(2), x[b].data(), b == 0);
    for (const auto& f : factors)
      if (f.blocks[0] == 0) builder.addResidual(*f.cost, nullptr, f.blocks);
    auto prior = std::make_shared<MarginalizationPrior>(builder.build());
    EXPECT_EQ(prior->blocks().size(), 3u);
    EXPECT_EQ(prior->numResiduals(), 4);  // full rank over blocks 1 and 3; 2 is untouched

    ceres::Problem reduced(popt);
    MarginalizationPriorCost prior_cost(prior);
    reduced.AddResidualBlock(&prior_cost, nullptr, {x[1].data(), x[2].data(), x[3].data()});
    for (const auto& f : factors) {
      if (f.blocks[0] == 0) continue;
      std::vector<double*> ps;
      for (int b : f.blocks) ps.push_back(x[b].data());
      reduced.AddResidualBlock(f.cost.get(), nullptr, ps);
    }
    solve(reduced);
    for (int b = 1; b < 4; ++b) EXPECT_LT((x[b] - full[b]).norm(), 1e-8) << "block " << b;
    const Eigen::MatrixXd C_red =
        covarianceOf(reduced, {x[1].data(), x[2].data(), x[3].data()});
    EXPECT_LT((C_red - C_full).norm(), 1e-9 * C_full.norm());
  }
}

// The Schur complement and its factorization reproduce H* = H_kk − H_km H_mm⁻¹ H_mk and
// g* = g_k − H_km H_mm⁻¹ g_m; eigenvalues below the threshold are dropped (rank-deficient).
TEST(MarginalizationPrior, FactorizesTheSchurComplement) {
  std::mt19937_64 rng(32);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd A(8, 7);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 7; ++j) A(i, j) = n(rng);
  A.col(6) = A.col(4) - A.col(5);  // a kept direction the data cannot see
  const Eigen::MatrixXd H = A.transpose() * A;
  Eigen::VectorXd r(8);
  for (int i = 0; i < 8; ++i) r[i] = n(rng);
  const Eigen::VectorXd g = A.transpose() * r;
  const std::vector<PriorBlock> blocks{PriorBlock::euclidean(3), PriorBlock::euclidean(4)};
  const std::vector<Eigen::VectorXd> x_lin{Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(4)};
  const MarginalizationPrior prior(blocks, {true, false}, x_lin, H, g);
  const Eigen::MatrixXd Hs = H.bottomRightCorner(4, 4) -
      H.bottomLeftCorner(4, 3) * H.topLeftCorner(3, 3).inverse() * H.topRightCorner(3, 4);
  const Eigen::VectorXd gs =
      g.tail(4) - H.bottomLeftCorner(4, 3) * H.topLeftCorner(3, 3).inverse() * g.head(3);
  EXPECT_EQ(prior.numResiduals(), 3);  // rank 3 of 4
  const Eigen::MatrixXd& J = prior.jacobian();
  EXPECT_LT((J.transpose() * J - Hs).norm(), 1e-9 * Hs.norm());
  EXPECT_LT((J.transpose() * prior.r0() - gs).norm(), 1e-9 * gs.norm());
}

// Pose-graph-like nonlinear example with the manifold: three keyframes joined by IMU
// factors, a prior on keyframe 0. Marginalizing keyframe 0 at the optimum leaves the
// optimum and the covariance of keyframes 1 and 2 unchanged.
TEST(MarginalizationPrior, NonlinearPoseExampleWithManifold) {
  std::mt19937_64 rng(33);
  for (int trial = 0; trial < 3; ++trial) {
    const auto m = test::ConstantRateMotion::random(rng, 0.5);
    const std::vector<double> t{0.0, 0.5, 1.0};
    std::vector<std::shared_ptr<ImuPreintegration>> pre;
    std::mt19937_64 noise(100 + trial);
    std::normal_distribution<double> n(0.0, 1.0);
    for (int k = 0; k < 2; ++k) {
      // Noisy IMU data, so the optimum is not the noise-free truth and residuals are nonzero.
      auto p = std::make_shared<ImuPreintegration>(ImuOptions(), m.g_W, m.b_g, m.b_a);
      for (const auto& s : m.samples(t[k], t[k + 1] - 0.005, 200.0))
        p->integrate(s.gyro + 0.02 * Eigen::Vector3d(n(noise), n(noise), n(noise)),
                     s.accel + 0.1 * Eigen::Vector3d(n(noise), n(noise), n(noise)), 0.005);
      pre.push_back(p);
    }
    // Prior on keyframe 0 (pose and speed-bias), itself a MarginalizationPrior with nothing
    // marginalized: r = W (x ⊟ x₀).
    std::vector<std::array<double, 7>> pose(3);
    std::vector<std::array<double, 9>> sb(3);
    for (int k = 0; k < 3; ++k) navStateToBlocks(m.at(t[k]), pose[k].data(), sb[k].data());
    const Eigen::VectorXd info_diag =
        (Eigen::VectorXd(15) << Eigen::VectorXd::Constant(3, 1.0),
         Eigen::VectorXd::Constant(3, 1e4), Eigen::VectorXd::Constant(3, 1.0),
         Eigen::VectorXd::Constant(6, 1e4)).finished();
    auto prior0 = std::make_shared<MarginalizationPrior>(
        std::vector<PriorBlock>{PriorBlock::pose(), PriorBlock::euclidean(9)},
        std::vector<bool>{false, false},
        std::vector<Eigen::VectorXd>{Eigen::Map<Eigen::VectorXd>(pose[0].data(), 7),
                                     Eigen::Map<Eigen::VectorXd>(sb[0].data(), 9)},
        Eigen::MatrixXd(info_diag.asDiagonal()), Eigen::VectorXd::Zero(15));
    MarginalizationPriorCost prior0_cost(prior0);
    ImuCostFunction imu01(pre[0]), imu12(pre[1]);

    PoseManifold manifold;
    ceres::Problem::Options popt;
    popt.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    popt.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem whole(popt);
    whole.AddResidualBlock(&prior0_cost, nullptr, pose[0].data(), sb[0].data());
    whole.AddResidualBlock(&imu01, nullptr, pose[0].data(), sb[0].data(), pose[1].data(),
                           sb[1].data());
    whole.AddResidualBlock(&imu12, nullptr, pose[1].data(), sb[1].data(), pose[2].data(),
                           sb[2].data());
    for (auto& p : pose) whole.SetManifold(p.data(), &manifold);
    solve(whole);
    const std::vector<const double*> kept{pose[1].data(), sb[1].data(), pose[2].data(),
                                          sb[2].data()};
    const Eigen::MatrixXd C_full = covarianceOf(whole, kept);

    // Marginalize keyframe 0 at the optimum.
    MarginalizationBuilder builder;
    const int p0 = builder.addBlock(PriorBlock::pose(), pose[0].data(), true);
    const int s0 = builder.addBlock(PriorBlock::euclidean(9), sb[0].data(), true);
    const int p1 = builder.addBlock(PriorBlock::pose(), pose[1].data(), false);
    const int s1 = builder.addBlock(PriorBlock::euclidean(9), sb[1].data(), false);
    builder.addResidual(prior0_cost, nullptr, {p0, s0});
    builder.addResidual(imu01, nullptr, {p0, s0, p1, s1});
    auto prior = std::make_shared<MarginalizationPrior>(builder.build());
    EXPECT_EQ(prior->numResiduals(), 15);
    MarginalizationPriorCost prior_cost(prior);

    // Reduced problem from a perturbed start.
    std::vector<std::array<double, 7>> pose_r(pose.begin() + 1, pose.end());
    std::vector<std::array<double, 9>> sb_r(sb.begin() + 1, sb.end());
    for (int k = 0; k < 2; ++k) {
      Eigen::Matrix<double, 6, 1> d;
      d << 0.5, -0.3, 0.2, 0.01, -0.02, 0.015;
      Eigen::Map<Eigen::Matrix<double, 7, 1>>(pose_r[k].data()) =
          posePlus(Eigen::Map<Eigen::Matrix<double, 7, 1>>(pose_r[k].data()), d);
      sb_r[k][0] += 0.1;
      sb_r[k][4] += 1e-3;
    }
    ceres::Problem reduced(popt);
    reduced.AddResidualBlock(&prior_cost, nullptr, pose_r[0].data(), sb_r[0].data());
    reduced.AddResidualBlock(&imu12, nullptr, pose_r[0].data(), sb_r[0].data(),
                             pose_r[1].data(), sb_r[1].data());
    for (auto& p : pose_r) reduced.SetManifold(p.data(), &manifold);
    solve(reduced);
    for (int k = 0; k < 2; ++k) {
      const Eigen::Map<const Eigen::Matrix<double, 7, 1>> a(pose_r[k].data());
      const Eigen::Map<const Eigen::Matrix<double, 7, 1>> b(pose[k + 1].data());
      EXPECT_LT(poseMinus(a, b).norm(), 1e-7) << "keyframe " << k + 1;
      const Eigen::Map<const Eigen::Matrix<double, 9, 1>> sa(sb_r[k].data()), sb_w(sb[k + 1].data());
      EXPECT_LT((sa - sb_w).norm(), 1e-7) << "keyframe " << k + 1;
    }
    const Eigen::MatrixXd C_red = covarianceOf(
        reduced, {pose_r[0].data(), sb_r[0].data(), pose_r[1].data(), sb_r[1].data()});
    // Compare in the whitened sense: C_full^-½ C_red C_full^-½ ≈ I.
    const Eigen::LLT<Eigen::MatrixXd> llt(C_full);
    const Eigen::MatrixXd Li = llt.matrixL().solve(Eigen::MatrixXd::Identity(30, 30));
    EXPECT_LT((Li * C_red * Li.transpose() - Eigen::MatrixXd::Identity(30, 30)).norm(), 1e-5);
  }
}

// Tangent Jacobians of the prior residual, away from x_lin so that Jr⁻¹(φ) ≠ I.
TEST(MarginalizationPrior, JacobiansMatchCentralDifferences) {
  std::mt19937_64 rng(34);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const bool tiny = trial % 4 == 0;
    Eigen::MatrixXd A(18, 15);
    for (int i = 0; i < 18; ++i)
      for (int j = 0; j < 15; ++j) A(i, j) = n(rng);
    Eigen::VectorXd r(18);
    for (int i = 0; i < 18; ++i) r[i] = n(rng);
    Eigen::Matrix<double, 7, 1> pose_lin, pose_x;
    setPose(Eigen::Vector3d(n(rng), n(rng), n(rng)),
            so3::ExpQuaternion(Eigen::Vector3d(n(rng), n(rng), n(rng))), pose_lin.data());
    Eigen::Matrix<double, 6, 1> d;
    for (int i = 0; i < 6; ++i) d[i] = (tiny ? 1e-9 : 0.5) * n(rng);
    pose_x = posePlus(pose_lin, d);
    const Eigen::VectorXd e_lin = test::uniformVector<3>(rng), e_x = test::uniformVector<3>(rng);
    const Eigen::VectorXd m_lin = test::uniformVector<6>(rng);
    const MarginalizationPrior prior(
        {PriorBlock::euclidean(6), PriorBlock::pose(), PriorBlock::euclidean(3)},
        {true, false, false}, {m_lin, pose_lin, e_lin}, A.transpose() * A, A.transpose() * r);
    std::vector<Eigen::MatrixXd> J;
    prior.residual({pose_x.data(), e_x.data()}, &J);
    expectJacobianNear(J[0], [&](const Eigen::VectorXd& dd) -> Eigen::VectorXd {
      const Pose7 p = posePlus(pose_x, dd);
      return prior.residual({p.data(), e_x.data()});
    }, 6, 1e-6);
    expectJacobianNear(J[1], [&](const Eigen::VectorXd& dd) -> Eigen::VectorXd {
      const Eigen::VectorXd e = e_x + dd;
      return prior.residual({pose_x.data(), e.data()});
    }, 3, 1e-6);
    // At x_lin the residual is r₀.
    EXPECT_LT((prior.residual({pose_lin.data(), e_lin.data()}) - prior.r0()).norm(), 1e-12);

    // The Ceres wrapper against ceres::GradientChecker through PoseManifold.
    auto shared = std::make_shared<MarginalizationPrior>(prior);
    const MarginalizationPriorCost cost(shared);
    test::GradientCheckOptions options;
    options.initial_step = 1e-4;
    options.strict = true;
    EXPECT_TRUE(test::passesGradientChecker(cost, {pose_x.data(), e_x.data()},
                                            test::poseManifolds({true, false}), options));
  }
}

// A robust loss is folded in as Ceres does: the builder's H and g equal those Ceres
// evaluates for the same residual through its own corrector.
TEST(MarginalizationBuilder, RobustLossMatchesCeres) {
  std::mt19937_64 rng(35);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd A(3, 2);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) A(i, j) = n(rng);
  Eigen::VectorXd z(3);
  z << 3.0, -2.0, 4.0;  // an outlier-sized residual: the Cauchy loss is in its robust part
  LinearCost cost({A}, z);
  ceres::CauchyLoss loss(1.0);
  Eigen::Vector2d x(0.3, -0.2);
  MarginalizationBuilder builder;
  builder.addBlock(PriorBlock::euclidean(2), x.data(), false);
  builder.addResidual(cost, &loss, {0});

  ceres::Problem::Options popt;
  popt.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  popt.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popt);
  problem.AddResidualBlock(&cost, &loss, x.data());
  std::vector<double> residuals, gradient;
  ceres::CRSMatrix jac;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, &residuals, &gradient, &jac);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(jac.num_rows, jac.num_cols);
  for (int row = 0; row < jac.num_rows; ++row)
    for (int k = jac.rows[row]; k < jac.rows[row + 1]; ++k) J(row, jac.cols[k]) = jac.values[k];
  const Eigen::Map<const Eigen::Vector2d> g(gradient.data());
  EXPECT_LT((builder.gradient() - g).norm(), 1e-12 * g.norm());
  EXPECT_LT((builder.hessian() - J.transpose() * J).norm(), 1e-12 * builder.hessian().norm());
}

TEST(MarginalizationPrior, RejectsMismatchedInput) {
  const std::vector<PriorBlock> blocks{PriorBlock::euclidean(2)};
  EXPECT_THROW(MarginalizationPrior(blocks, {false}, {Eigen::VectorXd::Zero(3)},
                                    Eigen::MatrixXd::Identity(2, 2), Eigen::VectorXd::Zero(2)),
               Error);
  EXPECT_THROW(MarginalizationPrior(blocks, {false}, {Eigen::VectorXd::Zero(2)},
                                    Eigen::MatrixXd::Identity(3, 3), Eigen::VectorXd::Zero(3)),
               Error);
  // A prior without information cannot become a Ceres residual block.
  auto empty = std::make_shared<MarginalizationPrior>(
      blocks, std::vector<bool>{false}, std::vector<Eigen::VectorXd>{Eigen::VectorXd::Zero(2)},
      Eigen::MatrixXd::Zero(2, 2), Eigen::VectorXd::Zero(2));
  EXPECT_EQ(empty->numResiduals(), 0);
  EXPECT_THROW(MarginalizationPriorCost{empty}, Error);
}

}  // namespace
}  // namespace sirvio

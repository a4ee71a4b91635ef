#include "factors/imu_preintegration.h"

#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "core/error.h"
#include "core/so3.h"
#include "test/factors/imu_motion.h"
#include "test/support/jacobian_check.h"
#include "test/support/random.h"

namespace sirvio {
namespace {

using test::ConstantRateMotion;

NavState predict(const ImuPreintegration& pre, const NavState& si) { return pre.predict(si); }

double rotationError(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return so3::Log(a.conjugate() * b).norm();
}

// Random IMU samples of a tumbling, accelerating vehicle, held over dt each.
std::vector<ImuPreintegration::Sample> randomSamples(std::mt19937_64& rng, int n, double dt,
                                                     double rate) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d w0(u(rng), u(rng), u(rng));
  const Eigen::Vector3d a0(u(rng), u(rng), 3.721 + u(rng));
  std::vector<ImuPreintegration::Sample> out;
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    out.push_back({rate * (w0 + 0.3 * Eigen::Vector3d(std::sin(3 * t), std::cos(2 * t), 1.0)),
                   a0 + 2.0 * Eigen::Vector3d(std::sin(t), std::cos(5 * t), std::sin(2 * t)), dt});
  }
  return out;
}

ImuPreintegration preintegrate(const std::vector<ImuPreintegration::Sample>& samples,
                               const ImuOptions& imu, const Eigen::Vector3d& bg,
                               const Eigen::Vector3d& ba) {
  ImuPreintegration pre(imu, SensorOptions().gravity_W, bg, ba);
  for (const auto& s : samples) pre.integrate(s.gyro, s.accel, s.dt);
  return pre;
}

TEST(ImuPreintegration, DefaultsToMarsGravity) {
  const ImuPreintegration pre(SensorOptions(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_EQ(pre.gravity(), Eigen::Vector3d(0.0, 0.0, -3.721));
}

// Noise-free constant-rate motion is integrated exactly (see imu_motion.h), biases included.
TEST(ImuPreintegration, ExactForNoiseFreeConstantRateMotion) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const ConstantRateMotion m = ConstantRateMotion::random(rng, trial % 4 == 0 ? 1e-9 : 0.8);
    const double t0 = 0.3, t1 = 0.8;
    ImuPreintegration pre(ImuOptions(), m.g_W, m.b_g, m.b_a);
    pre.integrate(m.samples(t0, t1, 200.0), t0, t1);
    EXPECT_NEAR(pre.deltaTime(), t1 - t0, test::kRoundOffTime);
    const NavState truth = m.at(t1);
    const NavState pred = predict(pre, m.at(t0));
    EXPECT_LT(rotationError(pred.q_WI, truth.q_WI), test::kRoundOffRotation);
    EXPECT_LT((pred.v_WI - truth.v_WI).norm(), test::kRoundOffVelocity);
    EXPECT_LT((pred.p_WI - truth.p_WI).norm(), test::kRoundOffPosition);
  }
}

// For arbitrary samples, the preintegrated deltas reproduce a direct world-frame integration
// of the same samples with the same hold-per-sample scheme.
TEST(ImuPreintegration, MatchesDirectWorldFrameIntegration) {
  std::mt19937_64 rng(12);
  const Eigen::Vector3d g = SensorOptions().gravity_W;
  for (int trial = 0; trial < 10; ++trial) {
    const auto samples = randomSamples(rng, 200, 0.005, 1.0);
    const Eigen::Vector3d bg(0.01, -0.02, 0.005), ba(0.1, 0.05, -0.2);
    const ImuPreintegration pre = preintegrate(samples, ImuOptions(), bg, ba);
    NavState s;
    s.q_WI = so3::ExpQuaternion(Eigen::Vector3d(0.3, -1.0, 2.0));
    s.v_WI = Eigen::Vector3d(40.0, -3.0, -56.0);
    s.p_WI = Eigen::Vector3d(10.0, 20.0, 12000.0);
    s.b_g = bg;  // at the linearization biases: no correction
    s.b_a = ba;
    const NavState pred = predict(pre, s);
    for (const auto& k : samples) {
      const Eigen::Matrix3d R = s.q_WI.toRotationMatrix();
      const Eigen::Vector3d a_W = R * (k.accel - ba) + g;
      s.p_WI += s.v_WI * k.dt + 0.5 * a_W * k.dt * k.dt;
      s.v_WI += a_W * k.dt;
      s.q_WI = so3::plus(s.q_WI, (k.gyro - bg) * k.dt);
    }
    // Two exact integrations in a different order of operations: round-off apart (position
    // 10× looser: 200 steps at 12 km, twice the length and altitude of the exact tests).
    EXPECT_LT(rotationError(pred.q_WI, s.q_WI), test::kRoundOffRotation);
    EXPECT_LT((pred.v_WI - s.v_WI).norm(), test::kRoundOffVelocity);
    EXPECT_LT((pred.p_WI - s.p_WI).norm(), 10 * test::kRoundOffPosition);
  }
}

// The preintegrated deltas as a function of a bias change δ = [δb_g δb_a], by full
// re-integration; their derivative at δ = 0 is the bias Jacobian block.
Eigen::VectorXd reintegratedDeltas(const std::vector<ImuPreintegration::Sample>& samples,
                                   const ImuPreintegration& ref, const Eigen::VectorXd& d) {
  const ImuPreintegration p = preintegrate(samples, ref.imuOptions(),
                                           ref.gyroBiasLin() + d.head<3>(),
                                           ref.accelBiasLin() + d.tail<3>());
  Eigen::VectorXd out(9);
  out << so3::Log(Eigen::Matrix3d(ref.deltaR().transpose() * p.deltaR())), p.deltaV(),
      p.deltaP();
  return out;
}

TEST(ImuPreintegration, BiasJacobiansMatchReintegration) {
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 20; ++trial) {
    // Every fourth case has a tiny body rate: Jr and Exp in their series branch.
    const auto samples = randomSamples(rng, 40, 0.005, trial % 4 == 0 ? 1e-8 : 1.5);
    const Eigen::Vector3d bg = test::uniformVector<3>(rng, 0.01);
    const Eigen::Vector3d ba = test::uniformVector<3>(rng, 0.1);
    const ImuPreintegration pre = preintegrate(samples, ImuOptions(), bg, ba);
    Eigen::Matrix<double, 9, 6> J = Eigen::Matrix<double, 9, 6>::Zero();
    J.block<3, 3>(0, 0) = pre.dR_dbg();
    J.block<3, 3>(3, 0) = pre.dv_dbg();
    J.block<3, 3>(3, 3) = pre.dv_dba();
    J.block<3, 3>(6, 0) = pre.dp_dbg();
    J.block<3, 3>(6, 3) = pre.dp_dba();
    expectJacobianNear(J, [&](const Eigen::VectorXd& d) {
      return reintegratedDeltas(samples, pre, d);
    }, 6, 1e-6);
  }
}

// First-order correction [F eq. 44] against re-integration: the error is second order in the
// bias change, so it shrinks about 4× each time the change is halved.
TEST(ImuPreintegration, FirstOrderBiasCorrectionIsSecondOrderAccurate) {
  std::mt19937_64 rng(14);
  const auto samples = randomSamples(rng, 200, 0.005, 1.5);
  const Eigen::Vector3d bg(0.002, -0.001, 0.003), ba(0.05, -0.02, 0.01);
  const ImuPreintegration pre = preintegrate(samples, ImuOptions(), bg, ba);
  const Eigen::Vector3d dbg(0.04, -0.03, 0.05), dba(0.4, 0.3, -0.5);
  std::vector<double> errors;
  for (double scale : {1.0, 0.5, 0.25, 0.125}) {
    const Eigen::Vector3d bg1 = bg + scale * dbg, ba1 = ba + scale * dba;
    const ImuPreintegration re = preintegrate(samples, ImuOptions(), bg1, ba1);
    Eigen::Matrix<double, 9, 1> e;
    e << so3::Log(Eigen::Matrix3d(pre.correctedDeltaR(bg1).transpose() * re.deltaR())),
        pre.correctedDeltaV(bg1, ba1) - re.deltaV(), pre.correctedDeltaP(bg1, ba1) - re.deltaP();
    errors.push_back(e.norm());
    // Zeroth order (no correction) is far worse than first order.
    Eigen::Matrix<double, 9, 1> e0;
    e0 << so3::Log(Eigen::Matrix3d(pre.deltaR().transpose() * re.deltaR())),
        pre.deltaV() - re.deltaV(), pre.deltaP() - re.deltaP();
    EXPECT_LT(e.norm(), 0.05 * e0.norm());
  }
  for (size_t k = 1; k < errors.size(); ++k) {
    const double ratio = errors[k - 1] / errors[k];
    EXPECT_GT(ratio, 3.6) << "halving " << k;
    EXPECT_LT(ratio, 4.4) << "halving " << k;
  }
}

// predict() applies the first-order correction to the biases of the state at i, and the
// IMU residual of the predicted state is zero.
TEST(ImuPreintegration, PredictUsesTheBiasesOfStateI) {
  std::mt19937_64 rng(18);
  const ConstantRateMotion m = ConstantRateMotion::random(rng, 0.8);
  ImuPreintegration pre(ImuOptions(), m.g_W, m.b_g + Eigen::Vector3d(1e-3, 0, 0), m.b_a);
  pre.integrate(m.samples(0.0, 0.1, 200.0), 0.0, 0.1);
  const NavState pred = pre.predict(m.at(0.0));
  const NavState truth = m.at(0.1);
  EXPECT_NEAR(pred.t, 0.1, test::kRoundOffTime);
  // Second order in a 1e-3 rad/s bias change over 0.1 s.
  EXPECT_LT(rotationError(pred.q_WI, truth.q_WI), 1e-9);
  EXPECT_LT((pred.p_WI - truth.p_WI).norm(), 1e-8);
  EXPECT_EQ(pred.b_g, m.b_g);
}

TEST(ImuPreintegration, RepropagatesOnlyPastTheThreshold) {
  std::mt19937_64 rng(15);
  const auto samples = randomSamples(rng, 20, 0.005, 1.0);
  ImuPreintegration pre = preintegrate(samples, ImuOptions(), Eigen::Vector3d::Zero(),
                                       Eigen::Vector3d::Zero());
  const Eigen::Vector3d small_bg(0.005, 0, 0), big_bg(0.02, 0, 0), ba(0.05, 0, 0);
  const uint64_t rev = pre.revision();
  EXPECT_FALSE(pre.repropagateIfNeeded(small_bg, ba));
  EXPECT_EQ(pre.revision(), rev);
  EXPECT_TRUE(pre.gyroBiasLin().isZero());
  EXPECT_TRUE(pre.repropagateIfNeeded(big_bg, ba));
  EXPECT_NE(pre.revision(), rev);
  const ImuPreintegration fresh = preintegrate(samples, ImuOptions(), big_bg, ba);
  EXPECT_EQ(pre.gyroBiasLin(), big_bg);
  // The same samples through the same arithmetic: equal to within a few ulps of each
  // quantity (ΔR, Δp and the Jacobians are O(1) or smaller; the covariance is far smaller).
  EXPECT_LT((pre.deltaR() - fresh.deltaR()).norm(), 1e-15);
  EXPECT_LT((pre.deltaP() - fresh.deltaP()).norm(), 1e-15);
  EXPECT_LT((pre.covariance() - fresh.covariance()).norm(), 1e-20);
  EXPECT_LT((pre.dp_dbg() - fresh.dp_dbg()).norm(), 1e-15);
  EXPECT_EQ(pre.samples().size(), samples.size());
}

TEST(ImuPreintegration, StreamWindowIsClippedToItsEnds) {
  ConstantRateMotion m;
  m.w_I = Eigen::Vector3d(0.1, 0.2, -0.3);
  m.a_W = Eigen::Vector3d(0.5, 0, 0);
  const auto samples = m.samples(0.0, 1.0, 200.0);
  ImuPreintegration pre(ImuOptions(), m.g_W, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  pre.integrate(samples, 0.0123, 0.4567);  // both ends between samples
  EXPECT_NEAR(pre.deltaTime(), 0.4567 - 0.0123, test::kRoundOffTime);
  // The same as holding sample 2 (t = 0.01) from 0.0123 and sample 91 (t = 0.455) to 0.4567.
  ImuPreintegration manual(ImuOptions(), m.g_W, Eigen::Vector3d::Zero(),
                           Eigen::Vector3d::Zero());
  manual.integrate(samples[2].gyro, samples[2].accel, 0.015 - 0.0123);
  for (int k = 3; k <= 90; ++k)
    manual.integrate(samples[k].gyro, samples[k].accel, samples[k + 1].t - samples[k].t);
  manual.integrate(samples[91].gyro, samples[91].accel, 0.4567 - 0.455);
  EXPECT_EQ(pre.samples().size(), manual.samples().size());
  // The same steps; only the clipped lengths' round-off differs (deltas are O(1)).
  EXPECT_LT((pre.deltaP() - manual.deltaP()).norm(), 1e-12);
  EXPECT_LT((pre.deltaV() - manual.deltaV()).norm(), 1e-12);
  EXPECT_LT((pre.deltaR() - manual.deltaR()).norm(), 1e-12);
  // Whole-sample windows of this motion are exact.
  ImuPreintegration aligned(ImuOptions(), m.g_W, Eigen::Vector3d::Zero(),
                            Eigen::Vector3d::Zero());
  aligned.integrate(samples, 0.1, 0.4);
  EXPECT_LT((predict(aligned, m.at(0.1)).p_WI - m.at(0.4).p_WI).norm(), test::kRoundOffPosition);
}

TEST(ImuPreintegration, RejectsBadInput) {
  ImuPreintegration pre(SensorOptions(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_THROW(pre.integrate(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0), Error);
  EXPECT_THROW(pre.integrate(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), -1e-3), Error);
  EXPECT_THROW(pre.integrate(Eigen::Vector3d::Constant(NAN), Eigen::Vector3d::Zero(), 1e-3),
               Error);
  // No samples: the residual covariance is singular and has no square root.
  EXPECT_THROW(pre.residualSqrtInformation(), Error);
  ConstantRateMotion m;
  EXPECT_THROW(pre.integrate(m.samples(0.0, 0.5, 200.0), 0.1, 0.9), Error);  // not covered
  EXPECT_THROW(pre.integrate(m.samples(0.0, 0.5, 200.0), 0.3, 0.3), Error);  // empty window
  auto shuffled = m.samples(0.0, 0.5, 200.0);
  std::swap(shuffled[10], shuffled[11]);
  EXPECT_THROW(pre.integrate(shuffled, 0.0, 0.5), Error);
  EXPECT_TRUE(pre.samples().empty());  // nothing was integrated by the failed calls
}

// ---- Covariance against Monte Carlo -------------------------------------------------------

struct MonteCarloResult {
  Matrix9 sample_cov;
  int runs;
};

// Preintegrates `runs` noisy copies of `samples` (white noise of the densities in `imu`, drawn
// as σ/√dt per sample) and returns the sample covariance of [δθ δv δp] about the noise-free
// preintegration, with δθ = Log(ΔR̄ᵀ ΔR̃).
MonteCarloResult monteCarlo(const std::vector<ImuPreintegration::Sample>& samples,
                            const ImuOptions& imu, int runs, uint64_t seed) {
  const ImuPreintegration ref =
      preintegrate(samples, imu, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  std::mt19937_64 gyro_rng(seed), accel_rng(seed + 1);  // one generator per noise source
  std::normal_distribution<double> n(0.0, 1.0);
  Matrix9 S = Matrix9::Zero();
  for (int run = 0; run < runs; ++run) {
    ImuPreintegration p(imu, SensorOptions().gravity_W, Eigen::Vector3d::Zero(),
                        Eigen::Vector3d::Zero());
    for (const auto& s : samples) {
      const double sg = imu.gyro_noise_density / std::sqrt(s.dt);
      const double sa = imu.accel_noise_density / std::sqrt(s.dt);
      const Eigen::Vector3d ng(n(gyro_rng), n(gyro_rng), n(gyro_rng));
      const Eigen::Vector3d na(n(accel_rng), n(accel_rng), n(accel_rng));
      p.integrate(s.gyro + sg * ng, s.accel + sa * na, s.dt);
    }
    Vector9 e;
    e << so3::Log(Eigen::Matrix3d(ref.deltaR().transpose() * p.deltaR())),
        p.deltaV() - ref.deltaV(), p.deltaP() - ref.deltaP();
    S += e * e.transpose();
  }
  return {S / runs, runs};
}

// The criterion a propagated covariance must meet: every variance within 10% of the sample
// variance, and the sample covariance whitened by it within 0.35 of I in Frobenius norm
// (for 2000 runs of a 9-vector the expected distance of a correct one is √(90/2000) ≈ 0.21).
::testing::AssertionResult covarianceMatches(const Matrix9& predicted, const Matrix9& sample) {
  for (int k = 0; k < 9; ++k) {
    const double rel = std::abs(sample(k, k) / predicted(k, k) - 1.0);
    if (rel > 0.10)
      return ::testing::AssertionFailure()
             << "variance " << k << ": predicted " << predicted(k, k) << " sample "
             << sample(k, k);
  }
  const Eigen::LLT<Matrix9> llt(predicted);
  const Eigen::Matrix<double, 9, 9> L_inv = llt.matrixL().solve(Matrix9::Identity());
  const double dist = (L_inv * sample * L_inv.transpose() - Matrix9::Identity()).norm();
  if (dist > 0.35)
    return ::testing::AssertionFailure() << "whitened sample covariance is " << dist
                                         << " from I";
  return ::testing::AssertionSuccess() << "whitened distance " << dist;
}

TEST(ImuPreintegration, CovarianceMatchesMonteCarlo) {
  std::mt19937_64 rng(16);
  const auto samples = randomSamples(rng, 100, 0.005, 1.0);  // 0.5 s at 200 Hz
  // Two noise mixes: both densities ten times the MPU-9250's, and a gyro-dominated one
  // (20× gyro, 1× accel) in which Δv and Δp are driven mostly through the rotation error,
  // so that the coupling blocks of A (−ΔR [a]× δt, ...) decide the result. (At 50× gyro the
  // rotation error, 0.05 rad, is large enough for second-order effects to shift the mean
  // of Δv by 0.4σ: first-order propagation no longer applies there.)
  const std::vector<std::pair<double, double>> mixes{{10.0, 10.0}, {20.0, 1.0}};
  for (size_t mix = 0; mix < mixes.size(); ++mix) {
    ImuOptions imu;
    imu.gyro_noise_density *= mixes[mix].first;
    imu.accel_noise_density *= mixes[mix].second;
    const MonteCarloResult mc = monteCarlo(samples, imu, 2000, 1234 + 10 * mix);
    const Matrix9 predicted = preintegrate(samples, imu, Eigen::Vector3d::Zero(),
                                           Eigen::Vector3d::Zero()).covariance();
    const auto ok = covarianceMatches(predicted, mc.sample_cov);
    EXPECT_TRUE(ok) << "mix " << mix;
    std::cout << "[ info     ] mix " << mix << ": " << ok.message() << "\n";

    // The criterion rejects wrong covariances: twice the noise density (σ), twice the power
    // spectral density (σ²), one sensor's density wrong, and the right variances without
    // their correlations.
    for (double factor : {2.0, std::sqrt(2.0)}) {
      ImuOptions wrong = imu;
      wrong.gyro_noise_density *= factor;
      wrong.accel_noise_density *= factor;
      const Matrix9 bad = preintegrate(samples, wrong, Eigen::Vector3d::Zero(),
                                       Eigen::Vector3d::Zero()).covariance();
      EXPECT_FALSE(covarianceMatches(bad, mc.sample_cov)) << "density factor " << factor;
    }
    ImuOptions wrong = imu;
    (mix == 0 ? wrong.accel_noise_density : wrong.gyro_noise_density) *= std::sqrt(2.0);
    const Matrix9 bad = preintegrate(samples, wrong, Eigen::Vector3d::Zero(),
                                     Eigen::Vector3d::Zero()).covariance();
    EXPECT_FALSE(covarianceMatches(bad, mc.sample_cov)) << "one density only";
    const Matrix9 diagonal = predicted.diagonal().asDiagonal();
    EXPECT_FALSE(covarianceMatches(diagonal, mc.sample_cov)) << "correlations dropped";
  }
}

TEST(ImuPreintegration, ResidualCovarianceAddsBiasRandomWalk) {
  std::mt19937_64 rng(17);
  const ImuOptions imu;
  const auto samples = randomSamples(rng, 20, 0.005, 1.0);
  const ImuPreintegration pre =
      preintegrate(samples, imu, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const Matrix15 S = pre.residualCovariance();
  EXPECT_TRUE((S.topLeftCorner<9, 9>() - pre.covariance()).isZero(0.0));
  const double dt = pre.deltaTime();
  EXPECT_NEAR(S(9, 9), imu.gyro_random_walk * imu.gyro_random_walk * dt, 1e-20);
  EXPECT_NEAR(S(14, 14), imu.accel_random_walk * imu.accel_random_walk * dt, 1e-20);
  EXPECT_EQ(S(9, 0), 0.0);
  const Matrix15 W = pre.residualSqrtInformation();
  EXPECT_TRUE((W * S * W.transpose()).isApprox(Matrix15::Identity(), 1e-8));
}

}  // namespace
}  // namespace sirvio

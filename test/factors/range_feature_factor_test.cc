#include "factors/range_feature_factor.h"

#include <gtest/gtest.h>

#include "test/factors/visual_test_scene.h"

namespace sirvio {
namespace {

using test::uniform;

// An LRF mounted off the camera centre by up to 20 cm and tilted by up to max_tilt rad.
LrfBeam randomBeam(std::mt19937_64& rng, double max_tilt) {
  return LrfBeam(
      test::makePose(test::randomRotation(rng, max_tilt), test::randomVector(rng, 0.2)));
}

// Range along the beam (o, d) to the plane {x : nᵀx = c}, the textbook ray–plane formula.
double rayPlaneRange(const LrfBeam& beam, const Eigen::Vector3d& n, double c) {
  return (c - n.dot(beam.origin_C())) / n.dot(beam.direction_C());
}

// With the beam on the optical axis the prediction is 1/ρ, bit for bit, whatever (α, β).
TEST(RangeFeatureFactor, AlignedBeamPredictsExactlyOneOverRho) {
  std::mt19937_64 rng(31);
  const LrfBeam axis = LrfBeam(Eigen::Isometry3d::Identity());
  for (int trial = 0; trial < 100; ++trial) {
    const double range = uniform(rng, 10.0, 14000.0);
    const RangeFeatureInit init = initRangeFeature(range, 1.0, axis);
    ASSERT_TRUE(init.valid);
    EXPECT_EQ(init.feature.alpha, 0.0);
    EXPECT_EQ(init.feature.beta, 0.0);
    EXPECT_EQ(init.feature.rho, 1.0 / range);
    const InverseDepthFeature f(uniform(rng, -1, 1), uniform(rng, -0.75, 0.75),
                                1.0 / uniform(rng, 10.0, 14000.0));
    double r = 0.0;
    ASSERT_TRUE(rangeFeatureResidual(1.0 / f.rho, f, axis, &r));
    EXPECT_EQ(r, 0.0);
    ASSERT_TRUE(rangeFeatureResidual(range, f, axis, &r));
    EXPECT_EQ(r, range - 1.0 / f.rho);
  }
}

// An offset, tilted LRF over a tilted plane: the helper's feature is the ray–plane point and
// the prediction from it is the ray–plane range.
TEST(RangeFeatureFactor, OffsetBeamAgreesWithRayPlaneIntersection) {
  std::mt19937_64 rng(32);
  for (int trial = 0; trial < 100; ++trial) {
    const LrfBeam beam = randomBeam(rng, 0.3);
    // Terrain plane facing the camera, up to 60° from fronto-parallel, 50 m to 12 km away.
    const Eigen::Vector3d n = (test::randomRotation(rng, 1.0) * Eigen::Vector3d::UnitZ());
    const double c = uniform(rng, 50.0, 12000.0) * n.z();
    const double range = rayPlaneRange(beam, n, c);
    ASSERT_GT(range, 0.0);
    const Eigen::Vector3d hit = beam.pointAt(range);

    const RangeFeatureInit init = initRangeFeature(range, 1.0, beam);
    ASSERT_TRUE(init.valid);
    const Eigen::Vector3d p = init.feature.pointInAnchor();
    EXPECT_LT((p - hit).norm(), 1e-12 * range);
    EXPECT_NEAR(n.dot(p), c, 1e-12 * range);
    double r = 1.0;
    ASSERT_TRUE(rangeFeatureResidual(range, init.feature, beam, &r));
    EXPECT_NEAR(r, 0.0, 1e-12 * range);
  }
}

// ∂r/∂(α, β, ρ) against central differences at ≥ 20 states per case: generic offset beams,
// features at the image border, far points (ρ down to 1e-7) and strongly tilted beams.
TEST(RangeFeatureFactor, JacobianMatchesCentralDifferences) {
  std::mt19937_64 rng(33);
  for (int kind = 0; kind < 4; ++kind) {
    for (int trial = 0; trial < 25; ++trial) {
      const LrfBeam beam = randomBeam(rng, kind == 3 ? 0.6 : 0.05);
      double depth = uniform(rng, 10.0, 14000.0);
      Eigen::Vector2d ab(uniform(rng, -0.1, 0.1), uniform(rng, -0.1, 0.1));
      if (kind == 1) ab = Eigen::Vector2d(trial % 2 ? 0.999 : -0.999, trial % 3 ? 0.749 : -0.749);
      if (kind == 2) depth = uniform(rng, 1e5, 1e7);
      const InverseDepthFeature f(ab.x(), ab.y(), 1.0 / depth);
      const double range_meas = depth * uniform(rng, 0.9, 1.1);
      double r;
      Eigen::RowVector3d J;
      ASSERT_TRUE(rangeFeatureResidual(range_meas, f, beam, &r, &J));
      EXPECT_TRUE(test::scaledJacobianNear(
          J,
          [&](const Eigen::VectorXd& d) {
            double out = 0.0;
            EXPECT_TRUE(rangeFeatureResidual(range_meas, InverseDepthFeature(f.vector() + d), beam,
                                             &out));
            return Eigen::VectorXd::Constant(1, out);
          },
          Eigen::Vector3d(1.0, 1.0, f.rho)))
          << "kind " << kind;
    }
  }
}

// The init covariance is the first-order image of σ_r through (α, β, ρ)(r): its range part
// equals σ² g gᵀ with g the numeric derivative of the helper, and it matches the sample
// covariance of helpers fed with noisy ranges.
TEST(RangeFeatureFactor, InitCovarianceIsTheLinearizedRangeNoise) {
  std::mt19937_64 rng(34);
  for (int trial = 0; trial < 20; ++trial) {
    const LrfBeam beam = randomBeam(rng, 0.3);
    const double range = uniform(rng, 20.0, 14000.0);
    const double sigma = 1.0;
    const RangeFeatureInit init = initRangeFeature(range, sigma, beam);
    ASSERT_TRUE(init.valid);
    const Eigen::MatrixXd g = test::numericJacobian(
        [&](const Eigen::VectorXd& d) {
          return Eigen::VectorXd(initRangeFeature(range + d[0], sigma, beam).feature.vector());
        },
        1, 1e-3 * range);  // (α, β) change by ~1e-9 per metre: steps of mm drown in round-off
    const Eigen::Matrix3d expected = sigma * sigma * g * g.transpose();
    EXPECT_LT((init.covariance - expected).norm(), 1e-7 * expected.norm());
    // σ_uv adds to (α, β) only.
    const RangeFeatureInit with_uv = initRangeFeature(range, sigma, beam, 1e-3);
    const Eigen::Matrix3d uv = with_uv.covariance - init.covariance;
    EXPECT_LT((uv - Eigen::Vector3d(1e-6, 1e-6, 0).asDiagonal().toDenseMatrix()).norm(), 1e-18);
  }
  // Identity T_CL: diag(σ_uv², σ_uv², σ²/r⁴).
  const RangeFeatureInit aligned =
      initRangeFeature(500.0, 2.0, LrfBeam(Eigen::Isometry3d::Identity()), 1e-3);
  const Eigen::Vector3d diag(1e-6, 1e-6, 4.0 / std::pow(500.0, 4));
  EXPECT_LT((aligned.covariance - Eigen::Matrix3d(diag.asDiagonal())).norm(), 1e-20);

  // Monte Carlo: 20000 noisy ranges at 200 m with σ = 1 m.
  const LrfBeam beam = randomBeam(rng, 0.3);
  std::normal_distribution<double> noise(0.0, 1.0);
  const int n = 20000;
  std::vector<Eigen::Vector3d> samples;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    samples.push_back(initRangeFeature(200.0 + noise(rng), 1.0, beam).feature.vector());
    mean += samples.back() / n;
  }
  Eigen::Matrix3d sample_cov = Eigen::Matrix3d::Zero();
  for (const auto& s : samples) sample_cov += (s - mean) * (s - mean).transpose() / (n - 1);
  const Eigen::Matrix3d predicted = initRangeFeature(200.0, 1.0, beam).covariance;
  // Rank one: compare along the predicted direction and check nothing lies across it.
  const Eigen::Vector3d u = predicted.col(2).normalized();
  const double var_pred = u.dot(predicted * u), var_sample = u.dot(sample_cov * u);
  EXPECT_NEAR(var_sample / var_pred, 1.0, 0.05);  // 5σ of the sample variance is 0.05
  EXPECT_LT((sample_cov - var_sample * u * u.transpose()).norm(), 1e-3 * var_sample);
}

TEST(RangeFeatureFactor, FlagsInvalidStates) {
  const LrfBeam axis = LrfBeam(Eigen::Isometry3d::Identity());
  double r = 42.0;
  EXPECT_FALSE(rangeFeatureResidual(100.0, InverseDepthFeature(0, 0, 0.0), axis, &r));
  EXPECT_FALSE(rangeFeatureResidual(100.0, InverseDepthFeature(0, 0, -0.01), axis, &r));
  EXPECT_EQ(r, 42.0);
  EXPECT_FALSE(initRangeFeature(0.0, 1.0, axis).valid);
  EXPECT_FALSE(initRangeFeature(-5.0, 1.0, axis).valid);
  // A beam pointing away from the camera's view (tilted past 90°).
  const LrfBeam backwards = LrfBeam(
      test::makePose(so3::Exp(Eigen::Vector3d(2.0, 0, 0)), Eigen::Vector3d::Zero()));
  EXPECT_FALSE(initRangeFeature(100.0, 1.0, backwards).valid);
  // A feature behind the LRF origin along the beam: an LRF 10 m ahead of a 5 m-deep point.
  const LrfBeam ahead = LrfBeam(
      test::makePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 10.0)));
  EXPECT_FALSE(rangeFeatureResidual(100.0, InverseDepthFeature(0, 0, 0.2), ahead, &r));
}

TEST(RangeFeatureFactor, CeresWrapperIsWhitenedAndPassesGradientChecker) {
  std::mt19937_64 rng(35);
  for (int trial = 0; trial < 20; ++trial) {
    const LrfBeam beam = randomBeam(rng, 0.3);
    const double range = uniform(rng, 10.0, 12000.0);
    const RangeFeatureInit init = initRangeFeature(range, 1.0, beam);
    double feature[3] = {init.feature.alpha + 0.01, init.feature.beta - 0.02,
                         init.feature.rho * 1.1};
    const double sigma = 0.7;
    const RangeFeatureCostFunction cost(range, sigma, beam);
    const double* params[] = {feature};
    double residual;
    ASSERT_TRUE(cost.Evaluate(params, &residual, nullptr));
    double r;
    rangeFeatureResidual(range, InverseDepthFeature(feature), beam, &r);
    EXPECT_NEAR(residual, r / sigma, 1e-12 * range);
    EXPECT_TRUE(test::passesGradientChecker(cost, {feature}, {nullptr},
                                            test::visualGradientCheck()));
  }
}

}  // namespace
}  // namespace sirvio

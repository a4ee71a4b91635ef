#include "eval/nees_band.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <boost/math/distributions/chi_squared.hpp>
#include <random>

#include "core/error.h"
#include "eval/state_error.h"

namespace sirvio {
namespace {

TEST(NeesBand, SingleRunBandOfChiSquare3) {
  // Tabulated χ²(3) quantiles: 0.2158 (2.5 %) and 9.3484 (97.5 %).
  const NeesBand b = neesBand(3, 1, 0.95);
  EXPECT_NEAR(b.lower, 0.21580, 1e-4);
  EXPECT_NEAR(b.upper, 9.34840, 1e-4);
  EXPECT_TRUE(b.contains(3.0));
  EXPECT_FALSE(b.contains(0.1));
  EXPECT_FALSE(b.contains(10.0));
}

TEST(NeesBand, AveragedOverRunsIsChiSquare3NOverN) {
  for (int runs : {10, 50, 100}) {
    const boost::math::chi_squared chi2(3.0 * runs);
    const NeesBand b = neesBand(3, runs, 0.95);
    EXPECT_NEAR(b.lower, boost::math::quantile(chi2, 0.025) / runs, 1e-8) << runs;
    EXPECT_NEAR(b.upper, boost::math::quantile(chi2, 0.975) / runs, 1e-8) << runs;
  }
  // The band narrows around 3 as runs are averaged.
  EXPECT_LT(neesBand(3, 100, 0.95).upper, 3.8);
  EXPECT_GT(neesBand(3, 100, 0.95).lower, 2.3);
  EXPECT_THROW(neesBand(3, 0, 0.95), Error);
  EXPECT_THROW(neesBand(3, 1, 1.0), Error);
}

// NEES of errors drawn from the covariance itself sits at the dimension and falls in the
// band at the band's rate; from a covariance twice too small it does not.
TEST(NeesBand, SamplesFromTheCovarianceFallInsideAtTheExpectedRate) {
  Eigen::Matrix3d P;
  P << 4.0, 1.0, 0.5, 1.0, 2.0, -0.3, 0.5, -0.3, 1.0;
  const Eigen::Matrix3d L = P.llt().matrixL();
  std::mt19937_64 rng(42);
  std::normal_distribution<double> normal;
  const NeesBand single = neesBand(3, 1, 0.95);
  const NeesBand averaged = neesBand(3, 10, 0.95);
  const int n = 20000;
  double sum = 0.0, sum_wrong = 0.0;
  int inside = 0, averages_inside = 0;
  double run_sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d e = L * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    const double x = nees(e, P);
    sum += x;
    sum_wrong += nees(e, 0.5 * P);
    inside += single.contains(x);
    run_sum += x;
    if (i % 10 == 9) {
      averages_inside += averaged.contains(run_sum / 10.0);
      run_sum = 0.0;
    }
  }
  // Standard errors: mean sqrt(6/n) = 0.017, rate sqrt(.95·.05/n) = 0.0015 (0.0049 for the
  // 2000 averages); tolerances are 3.5 of them.
  EXPECT_NEAR(sum / n, 3.0, 0.06);
  EXPECT_NEAR(double(inside) / n, 0.95, 0.0055);
  EXPECT_NEAR(double(averages_inside) / (n / 10), 0.95, 0.017);
  EXPECT_NEAR(sum_wrong / n, 6.0, 0.12);
}

}  // namespace
}  // namespace sirvio

#include <gtest/gtest.h>

#include "core/chi2.h"
#include "sim/terrain/terrain_factory.h"
#include "test/backend_ekf/ekf_sim_run.h"

// Consistency of the velocity covariance with range features: 20 feature-level MAHD descents
// (canyon terrain, seeds 101-120), each from a prior drawn from its own covariance. At each
// frame the runs' mean NEES ε̄ = (1/N) Σ ε_i must lie in the two-sided 95% band of χ²(3N)/N.
namespace sirvio::test {
namespace {

TEST(EkfNeesTest, VelocityNeesStaysInTheChi2BandWithRangeFeatures) {
  SensorOptions sensors;
  sim::SimOptions sim = loadSim("config/mahd.yaml", &sensors);
  sim.duration = 15.0;
  // From 6000 m rather than 12000 m, so that 15 s of flow teach the velocity (from 12000 m
  // its σ barely moves in 15 s and the band would test only the prior).
  sim.trajectory.start_altitude = 6000.0;
  const auto terrain = sim::makeTerrain(sim.terrain);
  EkfOptions ekf;
  ekf.lrf_mode = "range_feature";
  Matrix15 P = Matrix15::Zero();
  P.diagonal() << Eigen::Vector3d::Constant(100.0), Eigen::Vector3d::Constant(4.0),
      Eigen::Vector3d::Constant(1e-4), Eigen::Vector3d::Constant(1e-8),
      Eigen::Vector3d::Constant(1e-4);
  constexpr int kRuns = 20;
  std::vector<EkfRun> runs;
  for (int i = 0; i < kRuns; ++i) {
    const uint64_t seed = 101 + i;
    runs.push_back(runEkf(sim, sensors, ekf, seed,
                          [&](const NavState& t) { return sampledPrior(t, P, seed); }, terrain));
    ASSERT_FALSE(runs.back().status.diverged()) << "seed " << seed << ": " << runs.back().status.reason;
  }
  const size_t frames = runs[0].samples.size();
  const double lo = chi2Quantile(3 * kRuns, 0.025) / kRuns;
  const double hi = chi2Quantile(3 * kRuns, 0.975) / kRuns;
  int inside = 0, above = 0, n = 0;
  double mean_all = 0.0;
  for (size_t k = 0; k < frames; ++k) {
    double sum = 0.0;
    for (const EkfRun& r : runs) {
      ASSERT_EQ(r.samples.size(), frames);
      sum += r.samples[k].nees_v;
    }
    const double mean = sum / kRuns;
    mean_all += mean;
    ++n;
    inside += mean >= lo && mean <= hi;
    above += mean > hi;
  }
  mean_all /= n;
  // The runs must have learned the velocity, else the band would only test the prior.
  double sigma_end = 0.0;
  for (const EkfRun& r : runs) sigma_end += r.samples.back().sigma_v / kRuns;
  const double fraction = static_cast<double>(inside) / n;
  std::printf("velocity NEES over %d runs, %d frames: band [%.2f, %.2f], %.1f%% of frames "
              "inside, %.1f%% above, mean NEES %.2f (3 expected), "
              "velocity sigma %.3f m/s at the end (prior 2 m/s)\n",
              kRuns, n, lo, hi, 100.0 * fraction, 100.0 * above / n, mean_all, sigma_end);
  EXPECT_LT(sigma_end, 1.5);
  // A covariance 4x too small (or too large) leaves the band almost everywhere. With the SLAM
  // gate at 0.999, 100 % of the frames are inside on seeds 101-120 (this test), 201-220 and
  // 301-320; the 0.95 gate, which rejects 5 % of the inliers, gave 85.4 % and 80.1 %.
  EXPECT_GT(fraction, 0.95);
  EXPECT_GT(mean_all, 1.0);
  EXPECT_LT(mean_all, 9.0);
}

}  // namespace
}  // namespace sirvio::test

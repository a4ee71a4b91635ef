#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "core/lrf_beam.h"
#include "factors/range_facet_factor.h"
#include "test/backend_ekf/ekf_sim_run.h"

// xVIO's range-facet baseline on the MAHD canyon (rough terrain): facet updates happen, each
// is counted as accepted or gated, and the facet's planarity error (paper Fig. 8a) is
// reported through the estimator's hook, from the simulator's true terrain points.
namespace sirvio::test {
namespace {

TEST(EkfFacetTest, FacetUpdatesAreCountedAndTheirPlanarityErrorReported) {
  SensorOptions sensors;
  sim::SimOptions sim = loadSim("config/mahd.yaml", &sensors);
  sim.duration = 20.0;
  sim::SimulationStream stream(sim, sensors, 31);
  EkfOptions options;
  options.lrf_mode = "facet";
  EkfEstimator ekf(options, sensors);
  const LrfBeam beam(sensors.lrf.T_CL);
  ekf.setFacetPlanarityHook([&](double t, const std::array<uint64_t, 3>& ids)
                                -> std::optional<double> {
    std::array<Eigen::Vector3d, 3> P;
    for (int k = 0; k < 3; ++k) {
      bool found = false;
      for (const auto& tr : stream.featureSimulator()->tracks())
        if (tr.id == ids[k]) P[k] = tr.p_W, found = true;
      if (!found) return std::nullopt;
    }
    const Eigen::Isometry3d T_WC = stream.T_WC(t);
    const Eigen::Vector3d o = T_WC * beam.origin_C(), d = T_WC.linear() * beam.direction_C();
    const auto hit = stream.terrain()->intersect(o, d, 1e5);
    if (!hit) return std::nullopt;
    return facetPlanarityError(hit->distance, o, d, P);
  });
  sim::SimEvent e;
  bool initialized = false;
  double accepted = 0, gated = 0, reported = 0, worst = 0, sum_abs = 0;
  while (stream.next(&e)) {
    if (e.kind == sim::SimEvent::Kind::kImu) {
      if (!initialized) {
        NavState truth = e.truth;
        truth.t = e.imu.t;
        Matrix15 P = Matrix15::Identity() * 1e-4;
        P.topLeftCorner<3, 3>() *= 1e4;
        ekf.initialize(InitialState(truth, P));
        initialized = true;
      }
      ekf.addImu(e.imu);
    } else if (e.kind == sim::SimEvent::Kind::kTracks) {
      ekf.addFrame(e.tracks);
      ASSERT_FALSE(ekf.status().diverged()) << ekf.status().reason;
      const FrameDiagnostics diag = ekf.lastFrameDiagnostics();
      std::map<std::string, double> d(diag.begin(), diag.end());
      accepted += d["facet_updates_accepted"];
      gated += d["facet_updates_gated"];
      const double pe = d["facet_planarity_error"];
      if (std::isfinite(pe)) {
        ++reported;
        worst = std::max(worst, std::abs(pe));
        sum_abs += std::abs(pe);
        EXPECT_TRUE(std::isfinite(d["facet_predicted_range"]));
      }
    }
  }
  std::printf("facet: %.0f accepted, %.0f gated, planarity error reported for %.0f, mean |e| "
              "%.1f m, worst %.1f m\n",
              accepted, gated, reported, sum_abs / std::max(1.0, reported), worst);
  EXPECT_GT(accepted, 50.0);
  EXPECT_EQ(reported, accepted + gated);  // every evaluated facet gets its planarity error
  EXPECT_GT(worst, 0.0);
}

}  // namespace
}  // namespace sirvio::test

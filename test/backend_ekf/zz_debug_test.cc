#include <gtest/gtest.h>
#include "test/backend_ekf/ekf_sim_run.h"
namespace sirvio::test {
TEST(Dbg, Series) {
  SensorOptions sensors;
  sim::SimOptions sim = loadSim(getenv("CFG") ? getenv("CFG") : "config/scale_test.yaml", &sensors);
  sim.duration = std::atof(getenv("DUR") ? getenv("DUR") : "60");
  EkfOptions ekf;
  ekf.lrf_mode = getenv("MODE") ? getenv("MODE") : "none";
  if (getenv("DEPTH")) ekf.depth_init = getenv("DEPTH");
  if (getenv("IEKF")) ekf.iekf_iter = std::atoi(getenv("IEKF"));
  if (getenv("RATIO")) ekf.depth_sigma_ratio = std::atof(getenv("RATIO"));
  const EkfRun run = runEkf(sim, sensors, ekf, std::atoi(getenv("SEED") ? getenv("SEED") : "1"), [](const NavState& t) { return scaledPrior(t, std::atof(getenv("SCALE") ? getenv("SCALE") : "0.2")); });
  std::printf("status %s\n", run.status.reason.c_str());
  for (size_t i = 0; i < run.samples.size(); i += (getenv("STEP") ? std::atoi(getenv("STEP")) : 20)) {
    const auto& s = run.samples[i];
    std::printf("t %.1f ve %.3f %.3f %.3f pe %.1f %.1f %.1f nees %.2f |", s.t, s.v_error.x(), s.v_error.y(), s.v_error.z(), s.p_error.x(), s.p_error.y(), s.p_error.z(), s.nees_v);
    for (auto& [n, v] : s.diagnostics) if (v != 0 && n != "t") std::printf(" %s=%g", n.c_str(), v);
    std::printf("\n");
  }
}
}

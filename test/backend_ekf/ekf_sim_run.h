#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "backend_ekf/ekf_estimator.h"
#include "core/config.h"
#include "core/so3.h"
#include "sim/simulation.h"
#include "test/backend_ekf/ekf_test_state.h"

// Runs EkfEstimator on a feature-level SimulationStream and records, per accepted frame, the
// estimate against the truth (tests of backend_ekf only).
namespace sirvio::test {

struct EkfRunSample {
  double t = 0.0;
  Eigen::Vector3d v_error = Eigen::Vector3d::Zero();  // estimate − truth
  Eigen::Vector3d p_error = Eigen::Vector3d::Zero();
  double nees_v = 0.0;   // v_errorᵀ P_vv⁻¹ v_error
  double sigma_v = 0.0;  // √(trace P_vv / 3)
  FrameDiagnostics diagnostics;
};

struct EkfRun {
  std::vector<EkfRunSample> samples;
  EstimatorStatus status;
  Eigen::Vector3d initial_v_error = Eigen::Vector3d::Zero();
  double sum(const std::string& name) const {
    double s = 0.0;
    for (const auto& x : samples)
      for (const auto& [n, v] : x.diagnostics)
        if (n == name && std::isfinite(v)) s += v;
    return s;
  }
};

inline sim::SimOptions loadSim(const std::string& config, SensorOptions* sensors) {
  const ConfigFile file = ConfigFile::load(std::string(SIRVIO_SOURCE_DIR) + "/" + config);
  sim::SimOptions options;
  file.read("sim", options);
  file.read("sensors", *sensors);
  options.mode = "features";
  return options;
}

// The paper's scale test prior: position and velocity scaled by (1 + scale_error), so that
// their norms are off by that fraction (paper, "Scale observability"), with σ covering it.
inline InitialState scaledPrior(const NavState& truth, double scale_error) {
  NavState x = truth;
  x.p_WI *= 1.0 + scale_error;
  x.v_WI *= 1.0 + scale_error;
  Matrix15 P = Matrix15::Zero();
  const double sp = std::max(1.0, scale_error * truth.p_WI.norm());
  const double sv = std::max(0.1, scale_error * truth.v_WI.norm());
  P.diagonal() << Eigen::Vector3d::Constant(sp * sp), Eigen::Vector3d::Constant(sv * sv),
      Eigen::Vector3d::Constant(1e-4), Eigen::Vector3d::Constant(1e-6),
      Eigen::Vector3d::Constant(1e-4);
  return InitialState(x, P);
}

// A prior drawn from its own covariance (NEES runs): truth ⊞ N(0, P).
inline InitialState sampledPrior(const NavState& truth, const Matrix15& P, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  Eigen::Matrix<double, 15, 1> e;
  for (int i = 0; i < 15; ++i) e[i] = n01(rng);
  const Eigen::Matrix<double, 15, 1> d = Eigen::LLT<Matrix15>(P).matrixL() * e;
  return InitialState(perturbedNav(truth, d), P);
}

template <class PriorFn>
EkfRun runEkf(const sim::SimOptions& sim_options, const SensorOptions& sensors,
              const EkfOptions& ekf_options, uint64_t seed, PriorFn make_prior,
              std::shared_ptr<const sim::Terrain> terrain = nullptr) {
  sim::SimulationStream stream =
      terrain ? sim::SimulationStream(sim_options, sensors, seed, terrain)
              : sim::SimulationStream(sim_options, sensors, seed);
  EkfEstimator ekf(ekf_options, sensors);
  EkfRun run;
  sim::SimEvent e;
  bool initialized = false;
  while (stream.next(&e)) {
    if (e.kind == sim::SimEvent::Kind::kImu) {
      if (!initialized) {
        NavState truth = e.truth;
        truth.t = e.imu.t;
        const InitialState prior = make_prior(truth);
        run.initial_v_error = prior.state.v_WI - truth.v_WI;
        ekf.initialize(prior);
        initialized = true;
      }
      ekf.addImu(e.imu);
    } else if (e.kind == sim::SimEvent::Kind::kTracks) {
      const InputStatus s = ekf.addFrame(e.tracks);
      if (ekf.status().diverged()) break;
      if (!s.accepted) continue;
      const StateEstimate est = ekf.estimate();
      const NavState truth = stream.groundTruth(e.tracks.t);
      EkfRunSample sample;
      sample.t = e.tracks.t;
      sample.v_error = est.state.v_WI - truth.v_WI;
      sample.p_error = est.state.p_WI - truth.p_WI;
      const Eigen::Matrix3d Pvv = est.covariance.block<3, 3>(3, 3);
      sample.nees_v = sample.v_error.dot(Pvv.llt().solve(sample.v_error));
      sample.sigma_v = std::sqrt(Pvv.trace() / 3.0);
      sample.diagnostics = ekf.lastFrameDiagnostics();
      run.samples.push_back(sample);
    }
  }
  run.status = ekf.status();
  return run;
}

}  // namespace sirvio::test

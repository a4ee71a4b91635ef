#include "backend_ekf/ekf_estimator.h"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>

#include "backend_ekf/clone_window.h"
#include "backend_ekf/ekf_state.h"
#include "backend_ekf/feature_bounds.h"
#include "backend_ekf/feature_init.h"
#include "backend_ekf/imu_propagator.h"
#include "backend_ekf/range_update.h"
#include "backend_ekf/slam_update.h"
#include "core/chi2.h"
#include "core/error.h"
#include "core/input_checks.h"
#include "core/lrf_beam.h"
#include "core/time.h"
#include "factors/reprojection_factor.h"

namespace sirvio {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Diagnostics of one frame; the names are written once, in this order, for every frame.
struct FrameCounts {
  double slam_accepted = 0, slam_gated = 0, slam_invalid = 0;
  double facet_accepted = 0, facet_gated = 0, facet_no_triangle = 0, facet_invalid = 0;
  double facet_predicted_range = kNaN, facet_measured_range = kNaN, facet_planarity_error = kNaN;
  double features_initialized = 0, range_features_initialized = 0, range_features_missed = 0;
  double features_reanchored = 0, features_dropped = 0;
  double slam_features = 0, range_features = 0, clones = 0, ms = 0;

  FrameDiagnostics list(double t) const {
    return {{"t", t},
            {"slam_updates_accepted", slam_accepted},
            {"slam_updates_gated", slam_gated},
            {"slam_updates_invalid", slam_invalid},
            {"facet_updates_accepted", facet_accepted},
            {"facet_updates_gated", facet_gated},
            {"facet_no_triangle", facet_no_triangle},
            {"facet_invalid", facet_invalid},
            {"facet_predicted_range", facet_predicted_range},
            {"facet_measured_range", facet_measured_range},
            {"facet_planarity_error", facet_planarity_error},
            {"features_initialized", features_initialized},
            {"range_features_initialized", range_features_initialized},
            {"range_features_missed", range_features_missed},
            {"features_reanchored", features_reanchored},
            {"features_dropped", features_dropped},
            {"slam_features", slam_features},
            {"range_features", range_features},
            {"clones", clones},
            {"ms", ms}};
  }
};

}  // namespace

struct EkfEstimator::Impl {
  EkfOptions options;
  SensorOptions sensors;
  PinholeCamera camera;
  LrfBeam beam;
  double sigma_z = 0.0;
  double gate2 = 0.0, gate1 = 0.0;
  DepthPrior::Kind depth_kind = DepthPrior::Kind::kPosePrior;

  EkfState state;
  EstimatorStatus status;
  StateEstimate estimate;
  std::optional<ImuSample> last_imu;
  int64_t last_frame_ns = std::numeric_limits<int64_t>::min();
  // Tracks whose feature was dropped: never initialized again (a range feature would reuse
  // its one range reading, and a track that failed once is likely an outlier).
  std::set<uint64_t> dropped_tracks;
  FrameDiagnostics diagnostics;
  PlanarityHook planarity_hook;

  Impl(const EkfOptions& o, const SensorOptions& s)
      : options(o), sensors(s), camera(s.camera.camera()), beam(s.lrf.T_CL) {
    sigma_z = normalizedSigma(s.camera.pixel_noise_sigma, camera.fx());
    gate2 = chi2Quantile(2, o.chi2_probability);
    gate1 = chi2Quantile(1, o.facet_chi2_probability);
    const std::string d = o.effectiveDepthInit();
    depth_kind = d == "pose_prior"  ? DepthPrior::Kind::kPosePrior
                 : d == "lrf_plane" ? DepthPrior::Kind::kLrfPlane
                                    : DepthPrior::Kind::kConstant;
    diagnostics = FrameCounts{}.list(kNaN);
    if (!(o.min_rho < o.max_rho))
      throw Error("ekf: min_rho (" + std::to_string(o.min_rho) + ") must be below max_rho (" +
                  std::to_string(o.max_rho) + ")");
  }

  InputStatus refuse(const std::string& why) {
    LOG(WARNING) << "EkfEstimator: " << why;
    return InputStatus::refused(why);
  }

  void diverge(const std::string& why, double t) {
    status.code = EstimatorStatus::Code::kDiverged;
    status.reason = why;
    status.t = t;
    LOG(WARNING) << "EkfEstimator diverged at t = " << t << ": " << why;
  }

  // Propagates the IMU state to t holding `sample` constant, in steps of at most 1/rate.
  void propagateTo(double t, const ImuSample& sample) {
    const double max_step = 1.0 / sensors.imu.rate_hz;
    while (state.imu().t < t) {
      const double dt = std::min(max_step * 1.0000001, t - state.imu().t);
      ImuStep step = propagateImu(state.imu(), sample, dt, sensors.gravity_W, sensors.imu);
      if (t - step.state.t < 1e-12) step.state.t = t;
      state.propagate(step.state, step.Phi, step.Qd);
    }
  }

  void snapshot() {
    estimate.state = state.imu();
    estimate.covariance = state.imuCovariance();
  }

  // An ordinary feature with the weakest depth (largest σ_ρ/ρ), the first to give its slot.
  std::optional<uint64_t> weakestOrdinary() const {
    std::optional<uint64_t> worst;
    double worst_ratio = -1.0;
    const Eigen::MatrixXd& P = state.covariance();
    for (const auto& [id, f] : state.features()) {
      if (f.is_range_feature) continue;
      const double ratio = std::sqrt(P(f.index + 2, f.index + 2)) / std::abs(f.f.rho);
      if (ratio > worst_ratio) worst_ratio = ratio, worst = id;
    }
    return worst;
  }

  // Removes a SLAM feature the filter can no longer represent (docs/ekf.md, "Divergence and
  // dropped features"): a per-feature failure, not the filter's.
  void dropFeature(uint64_t id, const std::string& why, double t, FrameCounts* c) {
    LOG(WARNING) << "EkfEstimator: t = " << t << ": feature " << id << " dropped: " << why;
    state.removeFeature(id);
    dropped_tracks.insert(id);
    ++c->features_dropped;
  }

  void processFrame(const FrameTracks& frame, int64_t ns, FrameCounts* c);
};

EkfEstimator::EkfEstimator(const EkfOptions& options, const SensorOptions& sensors)
    : impl_(std::make_unique<Impl>(options, sensors)) {}

EkfEstimator::~EkfEstimator() = default;

void EkfEstimator::initialize(const InitialState& prior) {
  prior.validate("EkfEstimator::initialize");
  Impl& m = *impl_;
  m.state.reset(prior.state, prior.covariance);
  m.status = EstimatorStatus{EstimatorStatus::Code::kRunning, "", 0.0};
  m.last_imu.reset();
  m.last_frame_ns = std::numeric_limits<int64_t>::min();
  m.dropped_tracks.clear();
  m.snapshot();
}

InputStatus EkfEstimator::addImu(const ImuSample& s) {
  Impl& m = *impl_;
  if (m.status.code == EstimatorStatus::Code::kUninitialized)
    return m.refuse("IMU sample before initialize");
  if (m.status.diverged()) return m.refuse("diverged: " + m.status.reason);
  if (!std::isfinite(s.t) || !s.gyro.allFinite() || !s.accel.allFinite())
    return m.refuse("non-finite IMU sample");
  const double t0 = m.state.imu().t;
  if (m.last_imu && s.t < m.last_imu->t - clockJumpThreshold(m.sensors.imu)) {
    m.diverge("IMU clock went back by " + std::to_string(m.last_imu->t - s.t) + " s", s.t);
    return InputStatus::refused(m.status.reason);
  }
  if (s.t < t0 || (m.last_imu && s.t <= m.last_imu->t))
    return m.refuse("IMU sample at t = " + std::to_string(s.t) + " out of order (state at " +
                    std::to_string(t0) + ")");
  if (m.last_imu) {
    const double gap = s.t - m.last_imu->t;
    if (gap > m.options.max_imu_gap) {
      m.diverge("IMU gap of " + std::to_string(gap) + " s exceeds ekf.max_imu_gap", s.t);
      return InputStatus::refused(m.status.reason);
    }
    m.propagateTo(s.t, *m.last_imu);
  } else if (s.t - t0 > m.options.max_imu_gap) {
    return m.refuse("first IMU sample " + std::to_string(s.t - t0) +
                    " s after the prior's time");
  } else {
    // Before the first sample there is no reading to hold: the prior's time is the first
    // sample's (core/estimator.h), so this interval is normally empty.
    m.propagateTo(s.t, s);
  }
  m.last_imu = s;
  return InputStatus::ok();
}

InputStatus EkfEstimator::addFrame(const FrameTracks& frame) {
  Impl& m = *impl_;
  const auto start = std::chrono::steady_clock::now();
  FrameCounts counts;
  m.diagnostics = counts.list(frame.t);
  if (m.status.code == EstimatorStatus::Code::kUninitialized)
    return m.refuse("frame before initialize");
  if (m.status.diverged()) return m.refuse("diverged: " + m.status.reason);
  if (!std::isfinite(frame.t)) return m.refuse("non-finite frame time");
  const int64_t ns = toNanoseconds(frame.t);
  if (ns <= m.last_frame_ns || frame.t < m.state.imu().t)
    return m.refuse("frame at t = " + std::to_string(frame.t) + " out of order");
  if (!m.last_imu) return m.refuse("frame before any IMU sample");
  if (frame.t - m.last_imu->t > m.options.max_imu_gap)
    return m.refuse("frame " + std::to_string(frame.t - m.last_imu->t) +
                    " s after the last IMU sample");
  if (frame.obs.empty()) return m.refuse("frame at t = " + std::to_string(frame.t) +
                                         " without tracks");
  const std::string problem = frameTracksProblem(frame, m.sensors.lrf);
  if (!problem.empty())
    return m.refuse("frame at t = " + std::to_string(frame.t) + ": " + problem);

  m.propagateTo(frame.t, *m.last_imu);
  m.processFrame(frame, ns, &counts);
  m.last_frame_ns = ns;

  if (!m.status.diverged()) {
    const std::string problem = m.state.healthProblem();
    if (!problem.empty()) m.diverge(problem, frame.t);
  }
  m.snapshot();
  counts.slam_features = static_cast<double>(m.state.features().size());
  counts.range_features = 0;
  for (const auto& [id, f] : m.state.features()) counts.range_features += f.is_range_feature;
  counts.clones = static_cast<double>(m.state.clones().size());
  counts.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                  .count();
  m.diagnostics = counts.list(frame.t);
  return InputStatus::ok();
}

void EkfEstimator::Impl::processFrame(const FrameTracks& frame, int64_t ns, FrameCounts* c) {
  const Eigen::Isometry3d& T_IC = sensors.camera.T_IC;
  state.addClone(ns);

  // Lost tracks leave the state (an EKF marginalizes by deleting rows and columns).
  std::set<uint64_t> seen;
  for (const Observation& o : frame.obs) seen.insert(o.track_id);
  std::vector<uint64_t> lost;
  for (const auto& [id, f] : state.features())
    if (!seen.count(id)) lost.push_back(id);
  for (uint64_t id : lost) state.removeFeature(id);

  const FrameTracks mature = matureTracks(frame, options.min_track_length);
  const bool range_features = options.lrf_mode == "range_feature";
  const int max_features = options.n_slam_features_max;

  // Range features first: they have slot priority and are anchored in the past, so this
  // frame's observation updates them below.
  if (range_features) {
    for (const Observation& o : mature.obs) {
      if (!o.is_range_feature || state.feature(o.track_id) || dropped_tracks.count(o.track_id))
        continue;
      const CloneBlock* creation =
          cloneImagesBack(state, ns, o.track_length - 1, sensors.camera.rate_hz);
      if (!creation) {
        ++c->range_features_missed;
        continue;
      }
      const int64_t anchor = creation->t_ns;
      if (static_cast<int>(state.features().size()) >= max_features) {
        const std::optional<uint64_t> weakest = weakestOrdinary();
        if (!weakest) {
          ++c->range_features_missed;
          continue;
        }
        state.removeFeature(*weakest);
      }
      if (initializeRangeFeature(&state, o.track_id, o.range, anchor, beam, sensors.lrf.sigma,
                                 sigma_z))
        ++c->range_features_initialized;
      else
        ++c->range_features_missed;
    }
  }

  const SlamUpdateResult slam =
      slamUpdate(&state, mature.obs, ns, T_IC, sigma_z, gate2, options.iekf_iter);
  c->slam_accepted = slam.accepted;
  c->slam_gated = slam.gated;
  c->slam_invalid = slam.invalid;
  for (uint64_t id : slam.invalid_ids) dropFeature(id, "behind the observing camera", frame.t, c);
  const auto dropOutOfBounds = [&] {
    for (const OutOfBoundsFeature& f :
         featuresOutOfBounds(state, ns, T_IC, options.min_rho, options.max_rho))
      dropFeature(f.track_id, f.reason, frame.t, c);
  };
  dropOutOfBounds();

  if (options.lrf_mode == "facet" && frame.range) {
    const FacetUpdateResult f =
        rangeFacetUpdate(&state, mature.obs, ns, frame.range->range, sensors.lrf.sigma, camera,
                         T_IC, beam, gate1, options.iekf_iter);
    c->facet_measured_range = frame.range->range;
    using O = FacetUpdateResult::Outcome;
    c->facet_no_triangle = f.outcome == O::kNoTriangle;
    c->facet_invalid = f.outcome == O::kInvalidFacet;
    c->facet_gated = f.outcome == O::kGated;
    c->facet_accepted = f.outcome == O::kAccepted;
    if (f.outcome == O::kGated || f.outcome == O::kAccepted) {
      c->facet_predicted_range = f.predicted_range;
      if (planarity_hook)
        if (auto e = planarity_hook(frame.t, f.track_ids)) c->facet_planarity_error = *e;
    }
  }

  dropOutOfBounds();

  // Ordinary features while slots are free, longest tracks first, anchored at this clone.
  DepthPrior prior;
  prior.kind = depth_kind;
  prior.ground_height_W = options.ground_height_W;
  prior.sigma_range = sensors.lrf.sigma;
  prior.rho0 = options.rho0;
  prior.sigma_rho = options.sigma_rho;
  prior.depth_sigma_ratio = options.depth_sigma_ratio;
  const bool have_depth = depth_kind != DepthPrior::Kind::kLrfPlane || frame.range.has_value();
  if (frame.range) prior.range = frame.range->range;
  std::vector<const Observation*> candidates;
  for (const Observation& o : mature.obs)
    if (!state.feature(o.track_id) && !(range_features && o.is_range_feature) &&
        !dropped_tracks.count(o.track_id))
      candidates.push_back(&o);
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Observation* a, const Observation* b) {
                     return a->track_length > b->track_length;
                   });
  for (const Observation* o : candidates) {
    if (!have_depth || static_cast<int>(state.features().size()) >= max_features) break;
    if (initializePlanarFeature(&state, o->track_id, o->uv, ns, T_IC, beam, sigma_z, prior))
      ++c->features_initialized;
  }

  c->features_reanchored = trimWindow(&state, options.n_poses_max, T_IC);
}

StateEstimate EkfEstimator::estimate() const { return impl_->estimate; }

EstimatorStatus EkfEstimator::status() const { return impl_->status; }

FrameDiagnostics EkfEstimator::lastFrameDiagnostics() const { return impl_->diagnostics; }

void EkfEstimator::setFacetPlanarityHook(PlanarityHook hook) {
  impl_->planarity_hook = std::move(hook);
}

}  // namespace sirvio

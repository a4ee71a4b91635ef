#include "backend_sliding/sliding_window_estimator.h"

#include <ceres/solver.h>
#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "backend_sliding/covariance_recovery.h"
#include "backend_sliding/estimator_access.h"
#include "backend_sliding/facet_gate.h"
#include "backend_sliding/marginalizer.h"
#include "backend_sliding/predicted_covariance.h"
#include "backend_sliding/window_factors.h"
#include "backend_sliding/window_state.h"
#include "core/chi2.h"
#include "core/error.h"
#include "core/input_checks.h"
#include "core/lrf_beam.h"
#include "core/time.h"
#include "factors/anchored_inverse_depth.h"
#include "factors/imu_factor.h"
#include "factors/plane_depth_prior_factor.h"
#include "factors/plane_inverse_depth.h"
#include "factors/range_feature_factor.h"

namespace sirvio {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The diagnostics' names, in their one order.
const std::vector<std::string>& diagnosticNames() {
  static const std::vector<std::string> names = {
      "solved",         "keyframe",          "window_states",      "features",
      "range_features", "factors",           "reprojection_factors", "range_factors",
      "facet_factors",  "facets_refused",    "iterations",         "cost_before",
      "cost_after",     "solve_ms",          "marginalization_ms", "covariance_ms",
      "marginalized_features", "prior_rank", "promoted_frames",    "range_features_lost",
      "repropagations", "imu_gaps",      "moved_features",     "features_dropped",
      "observations_dropped", "facets_gated", "facet_gate_ms"};
  return names;
}

}  // namespace

class SlidingWindowEstimator::Impl {
 public:
  Impl(const SlidingOptions& options, const SensorOptions& sensors)
      : options_(options),
        sensors_(sensors),
        builder_(options, sensors),
        beam_(sensors.lrf.T_CL) {
    sensors.validate("sensors");
    if (!(options.facet_chi2_probability > 0.0 && options.facet_chi2_probability <= 1.0))
      throw Error("", 0, "sliding.facet_chi2_probability must lie in (0, 1]");
    facet_gate_ = options.facet_chi2_probability < 1.0
                      ? chi2Quantile(1, options.facet_chi2_probability)
                      : std::numeric_limits<double>::infinity();
    resetDiagnostics(false);
  }

  void initialize(const InitialState& prior) {
    prior.validate("SlidingWindowEstimator::initialize");
    if (status_.code != EstimatorStatus::Code::kUninitialized)
      throw Error("SlidingWindowEstimator: initialize() called twice");
    WindowFrame first;
    first.frame = 0;
    first.t = prior.state.t;
    first.keyframe = true;
    first.setNavState(prior.state);
    window_.frames.emplace(first.frame, first);
    // The prior is a Gaussian on the first state, in square-root form: r = W (x ⊟ x̂) with
    // W = L⁻¹ for P = L Lᵀ (block tangent order), whatever the spread of its sigmas.
    const Matrix15 P = errorToBlockOrder(prior.covariance);
    const Eigen::LLT<Matrix15> llt(P);
    const Matrix15 W = llt.matrixL().solve(Matrix15::Identity());
    std::vector<Eigen::VectorXd> x_lin = {
        Eigen::Map<const Eigen::VectorXd>(first.pose, 7),
        Eigen::Map<const Eigen::VectorXd>(first.speed_bias, 9)};
    window_.prior = WindowPrior{
        std::make_shared<MarginalizationPrior>(MarginalizationPrior::fromSquareRoot(
            {PriorBlock::pose(), PriorBlock::euclidean(9)}, x_lin, W,
            Eigen::VectorXd::Zero(15))),
        {BlockRef::pose(0), BlockRef::speedBias(0)}};
    estimate_.state = prior.state;
    estimate_.covariance = prior.covariance;
    last_imu_t_ = prior.state.t;
    status_.code = EstimatorStatus::Code::kRunning;
  }

  InputStatus addImu(const ImuSample& s) {
    if (auto refused = refuseIfNotRunning("IMU sample")) return *refused;
    if (!std::isfinite(s.t) || !s.gyro.allFinite() || !s.accel.allFinite())
      return refuse("IMU sample with a non-finite value");
    if (!imu_.empty() && s.t < imu_.back().t - clockJumpThreshold(sensors_.imu)) {
      diverge("IMU clock went back by " + std::to_string(imu_.back().t - s.t) + " s", s.t);
      return InputStatus::refused(status_.reason);
    }
    if (s.t < last_imu_t_ || (!imu_.empty() && s.t <= imu_.back().t))
      return refuse("IMU sample out of order (t " + std::to_string(s.t) + ")");
    if (!imu_.empty() && s.t - imu_.back().t > options_.max_imu_gap) {
      diverge("IMU gap of " + std::to_string(s.t - imu_.back().t) +
                  " s exceeds sliding.max_imu_gap",
              s.t);
      return InputStatus::refused(status_.reason);
    }
    if (!imu_.empty() && s.t - imu_.back().t > 2.5 / sensors_.imu.rate_hz) {
      // The contract lets a back-end hold the last reading over a gap; say so once per gap.
      LOG(WARNING) << "sliding: IMU gap of " << s.t - imu_.back().t << " s before t " << s.t
                   << ", bridged by holding the last reading";
      ++imu_gaps_;
    }
    imu_.push_back(s);
    last_imu_t_ = s.t;
    return InputStatus::ok();
  }

  InputStatus addFrame(const FrameTracks& tracks);

  StateEstimate estimate() const { return estimate_; }
  EstimatorStatus status() const { return status_; }
  FrameDiagnostics lastFrameDiagnostics() const { return diagnostics_; }

  const WindowState& window() const { return window_; }
  WindowState& window() { return window_; }
  const ImuLinks& imuLinks() const { return links_; }

  std::vector<NavState> windowStates() const {
    std::vector<NavState> out;
    for (const auto& [id, f] : window_.frames) out.push_back(f.navState());
    return out;
  }

 private:
  std::optional<InputStatus> refuseIfNotRunning(const std::string& what) {
    if (status_.code == EstimatorStatus::Code::kUninitialized)
      return refuse(what + " before initialize()");
    if (status_.diverged()) return refuse(what + " after divergence: " + status_.reason);
    return std::nullopt;
  }
  InputStatus refuse(const std::string& why) {
    LOG(WARNING) << "sliding: refused " << why;
    return InputStatus::refused(why);
  }
  void diverge(const std::string& why, double t) {
    status_.code = EstimatorStatus::Code::kDiverged;
    status_.reason = why;
    status_.t = t;
    LOG(WARNING) << "sliding: diverged at t " << t << ": " << why;
  }
  void resetDiagnostics(bool accepted) {
    diagnostics_.clear();
    for (const auto& name : diagnosticNames()) diagnostics_.emplace_back(name, 0.0);
    set("solved", accepted ? 1.0 : 0.0);
  }
  void set(const std::string& name, double value) {
    for (auto& [n, v] : diagnostics_)
      if (n == name) v = value;
  }

  // The IMU samples covering [t0, t1]: from the last one at or before t0, with the last
  // reading held up to t1 when the stream stops short of it.
  std::vector<ImuSample> imuCovering(double t0, double t1) const {
    std::vector<ImuSample> out;
    auto it = std::upper_bound(imu_.begin(), imu_.end(), t0,
                               [](double t, const ImuSample& s) { return t < s.t; });
    if (it != imu_.begin()) --it;
    for (; it != imu_.end() && it->t < t1; ++it) out.push_back(*it);
    if (out.empty() || out.front().t > t0) {
      ImuSample first = out.empty() ? imu_.back() : out.front();
      first.t = t0;
      out.insert(out.begin(), first);
    }
    if (out.back().t < t1) {
      ImuSample last = out.back();
      last.t = t1;
      out.push_back(last);
    }
    return out;
  }

  // Preintegrates from window frame i to its successor at i's current biases.
  void relink(uint64_t i) {
    auto it = window_.frames.find(i);
    auto next = std::next(it);
    if (next == window_.frames.end()) {
      links_.erase(i);
      return;
    }
    const NavState s = it->second.navState();
    auto pre = std::make_shared<ImuPreintegration>(sensors_, s.b_g, s.b_a,
                                                   options_.preintegration);
    pre->integrate(imuCovering(it->second.t, next->second.t), it->second.t, next->second.t);
    links_[i] = pre;
  }

  // Inserts a state at image `frame` into the window, predicted from its predecessor.
  WindowFrame& insertFrame(WindowFrame f) {
    auto next = window_.frames.upper_bound(f.frame);
    auto prev = std::prev(next);
    const uint64_t prev_id = prev->first;
    const NavState s = prev->second.navState();
    ImuPreintegration pre(sensors_, s.b_g, s.b_a, options_.preintegration);
    pre.integrate(imuCovering(s.t, f.t), s.t, f.t);
    NavState predicted = pre.predict(s);
    predicted.t = f.t;
    f.setNavState(predicted);
    f.pose_lin.reset();
    f.speed_bias_lin.reset();
    WindowFrame& inserted = window_.frames.emplace(f.frame, f).first->second;
    relink(prev_id);
    relink(f.frame);
    return inserted;
  }

  bool isKeyframe(const WindowFrame& f) const {
    const WindowFrame* last = nullptr;
    for (auto it = window_.frames.rbegin(); it != window_.frames.rend(); ++it)
      if (it->second.keyframe && it->first != f.frame) {
        last = &it->second;
        break;
      }
    if (!last) return true;
    if (f.t - last->t >= options_.keyframe_max_interval - 1e-9) return true;
    double parallax = 0.0;
    int common = 0;
    for (const auto& [track, uv] : f.obs) {
      const auto o = last->obs.find(track);
      if (o == last->obs.end()) continue;
      parallax += (uv - o->second).norm();
      ++common;
    }
    if (common < 8) return true;
    const double fx = sensors_.camera.camera().fx();
    return fx * parallax / common >= options_.keyframe_parallax_px;
  }

  double planeHeightForDepth() const {
    const std::string mode = options_.depthInit();
    if (mode == "lrf_plane") {
      // The LRF hit point of the newest window state with a reading: X = T_WC·(o + r d).
      for (auto it = window_.frames.rbegin(); it != window_.frames.rend(); ++it) {
        if (!it->second.range) continue;
        const Eigen::Isometry3d T_WC =
            isometryFromPoseBlock(it->second.pose) * sensors_.camera.T_IC;
        return (T_WC * beam_.pointAt(*it->second.range)).z();
      }
    }
    return options_.ground_height;
  }

  // A new feature's inverse depth: lrf_plane through the anchor image's own LRF hit point,
  // with depth_prior on also a measurement (factors/plane_depth_prior_factor.h) as in the
  // EKF's augmentation (backend_ekf/feature_init.h). An anchor image without a reading takes
  // the plane through the newest hit point, and pose_prior the prior's ground plane, as a
  // starting value only: the pose-prior plane is placed by the estimated altitude, and as a
  // factor it gave the prior scale information nothing measured (without the LRF, σ_ε 0.041
  // against 0.16 after 40 s of the scale test; docs/sliding_window.md, "Depth prior").
  struct InitialDepth {
    double rho = 0.0;
    std::optional<PlaneDepthPrior> prior;
  };
  std::optional<InitialDepth> initialInverseDepth(const WindowFrame& anchor,
                                                  const Eigen::Vector2d& uv) const {
    const std::string mode = options_.depthInit();
    if (mode == "constant") return InitialDepth{options_.constant_inverse_depth, std::nullopt};
    const Eigen::Isometry3d T_WIa = isometryFromPoseBlock(anchor.pose);
    const Eigen::Isometry3d& T_IC = sensors_.camera.T_IC;
    const bool own_reading = mode == "lrf_plane" && anchor.range.has_value();
    const PlaneDepth d =
        own_reading
            ? planeInverseDepth(T_WIa, T_IC, uv, 0.0, anchor.range, beam_)
            : planeInverseDepth(T_WIa, T_IC, uv, planeHeightForDepth(), std::nullopt, beam_);
    if (!d.valid) return std::nullopt;
    InitialDepth out{d.rho, std::nullopt};
    if (!options_.depth_prior || !own_reading) return out;
    PlaneDepthPrior prior;
    prior.plane = PlaneDepthPrior::Plane::kLrfHit;
    prior.range = *anchor.range;
    const double sigma_plane = options_.depth_sigma_ratio * d.rho;
    const double sigma_from_range = d.J_range * sensors_.lrf.sigma;
    prior.sigma = std::sqrt(sigma_plane * sigma_plane + sigma_from_range * sigma_from_range);
    out.prior = prior;
    return out;
  }

  void addRangeFeatures(const FrameTracks& mature, uint64_t frame_index);
  void addOrdinaryFeatures(const FrameTracks& mature);
  bool solveAndRecover(double t);

  // Unless every image is solved (solve_images), an image that is no keyframe, promoted none
  // and follows the last solved state directly is not solved (its observations leave with it
  // at the next image). Not the default: the window's states then miss the pull of those
  // observations before the marginalization linearizes at them, and from a prior tens of m/s
  // off the window may never converge (docs/sliding_window.md, "Keyframe-only solves").
  bool predictsInsteadOfSolving(int promoted_before) const {
    if (options_.solvesEveryImage() || window_.newest().keyframe || promoted_ != promoted_before)
      return false;
    if (options_.solve_images == "keyframes_after_first_window" && states_marginalized_ == 0)
      return false;
    if (!last_solved_ || window_.frames.size() < 2 ||
        window_.numKeyframes() > options_.window_size)
      return false;
    return std::prev(window_.frames.end(), 2)->first == last_solved_->frame;
  }

  // The newest state as insertFrame predicted it from the last solved one, with that state's
  // marginal covariance carried through their IMU link (predicted_covariance.h).
  bool reportPrediction(double t) {
    const auto from = std::prev(window_.frames.end(), 2);
    const Matrix15 P = predictedCovariance(last_solved_->covariance, from->second.navState(),
                                           *links_.at(from->first));
    if (std::sqrt(P.block<3, 3>(0, 0).trace()) > options_.max_position_sigma) {
      diverge("position sigma beyond max_position_sigma", t);
      return false;
    }
    estimate_.state = window_.newest().navState();
    estimate_.covariance = P;
    set("features", window_.features.size());
    set("range_features", window_.numRangeFeatures());
    return true;
  }

  // Whether a feature can leave the window with its factors alone: none of them, nor the
  // feature's block, is in the prior.
  bool droppable(uint64_t track) const {
    const WindowFeature& f = window_.features.at(track);
    if (f.first_anchor_factors_in_prior) return false;
    if (!window_.prior) return true;
    const auto& blocks = window_.prior->blocks;
    return std::find(blocks.begin(), blocks.end(), BlockRef::feature(track)) == blocks.end();
  }

  SlidingOptions options_;
  SensorOptions sensors_;
  WindowFactorBuilder builder_;
  double facet_gate_ = 0.0;  // χ²₁ threshold of the range facet
  LrfBeam beam_;
  EstimatorStatus status_;
  StateEstimate estimate_;
  FrameDiagnostics diagnostics_;

  std::vector<ImuSample> imu_;
  double last_imu_t_ = 0.0;
  WindowState window_;
  ImuLinks links_;
  std::map<uint64_t, WindowFrame> recent_;  // dropped non-keyframes, for promotion
  uint64_t frame_count_ = 0;
  std::vector<WindowFactor> factors_;  // those of the last solve
  struct SolvedState {
    uint64_t frame;
    Matrix15 covariance;
  };
  std::optional<SolvedState> last_solved_;  // the newest state of the last solve
  int imu_gaps_ = 0, promoted_ = 0, range_lost_ = 0, repropagations_ = 0, dropped_ = 0;
  int dropped_observations_ = 0;
  uint64_t states_marginalized_ = 0;
};

InputStatus SlidingWindowEstimator::Impl::addFrame(const FrameTracks& tracks) {
  resetDiagnostics(false);
  if (auto refused = refuseIfNotRunning("frame")) return *refused;
  if (!std::isfinite(tracks.t)) return refuse("frame with a non-finite time");
  // A first image at the prior's own time gives its observations to the first state.
  const bool at_prior = window_.frames.size() == 1 && window_.newest().obs.empty() &&
                        toNanoseconds(tracks.t) == toNanoseconds(window_.newest().t);
  if (tracks.t <= window_.newest().t && !at_prior)
    return refuse("frame out of order (t " + std::to_string(tracks.t) + ")");
  const uint64_t frame_index = ++frame_count_;
  if (tracks.obs.empty()) return refuse("frame without observations");
  if (!imu_.empty() && tracks.t - imu_.back().t > options_.max_imu_gap)
    return refuse("frame " + std::to_string(tracks.t - imu_.back().t) +
                  " s after the last IMU sample");
  // The link from the newest state needs an IMU sample strictly inside it: one held reading
  // alone gives a singular preintegration covariance (δp and δv driven by the same noise),
  // and the IMU factor's construction threw.
  if (!at_prior) {
    const double t_newest = window_.newest().t;
    auto inside = std::upper_bound(imu_.begin(), imu_.end(), t_newest,
                                   [](double t, const ImuSample& s) { return t < s.t; });
    if (inside == imu_.end() || !(inside->t < tracks.t))
      return refuse("frame at t " + std::to_string(tracks.t) + " without an IMU sample since t " +
                    std::to_string(t_newest));
  }
  const std::string problem = frameTracksProblem(tracks, sensors_.lrf);
  if (!problem.empty()) return refuse("frame at t " + std::to_string(tracks.t) + ": " + problem);

  // The newest state leaves the window when it turned out to be no keyframe (VINS-Mono's
  // second-newest marginalization without a prior); it stays at hand for promotion.
  WindowFrame& last = window_.newest();
  if (!last.keyframe && window_.frames.size() > 1) {
    WindowFrame dropped = last;
    const uint64_t id = last.frame;
    window_.frames.erase(id);
    links_.erase(id);
    recent_.emplace(id, dropped);
  }

  if (at_prior) {
    // The first state becomes this image's, under its image index.
    WindowFrame first = window_.newest();
    window_.frames.clear();
    first.frame = frame_index;
    for (const Observation& o : tracks.obs) first.obs[o.track_id] = o.uv;
    if (tracks.range) first.range = tracks.range->range;
    window_.frames.emplace(frame_index, first);
    window_.prior->blocks = {BlockRef::pose(frame_index), BlockRef::speedBias(frame_index)};
  } else {
    WindowFrame f;
    f.frame = frame_index;
    f.t = tracks.t;
    for (const Observation& o : tracks.obs) f.obs[o.track_id] = o.uv;
    if (tracks.range) f.range = tracks.range->range;
    f.keyframe = isKeyframe(f);
    insertFrame(f);
  }

  const FrameTracks mature = matureTracks(tracks, options_.min_track_length);
  const int promoted_before = promoted_;
  if (options_.lrf_mode == "range_feature") addRangeFeatures(mature, frame_index);
  addOrdinaryFeatures(mature);

  set("keyframe", window_.newest().keyframe ? 1.0 : 0.0);
  if (predictsInsteadOfSolving(promoted_before)) {
    if (!reportPrediction(tracks.t)) return InputStatus::ok();
  } else {
    if (!solveAndRecover(tracks.t)) return refuse("solve failed: " + status_.reason);
    set("solved", 1.0);
  }

  // Marginalize the oldest state once K keyframes are exceeded.
  const auto t0 = std::chrono::steady_clock::now();
  int marginalized = 0, moved = 0;
  int prior_rank = window_.prior ? window_.prior->prior->numResiduals() : 0;
  while (window_.numKeyframes() > options_.window_size) {
    try {
      // After a first marginalization in this frame (a promotion added keyframes), the
      // factors name blocks that are gone: rebuild them on the window as it is now, or the
      // next prior would lose the current one (and with it the gauge).
      if (factors_.empty()) {
        FactorCounts counts;
        factors_ = builder_.build(window_, links_, &counts);
      }
      const MarginalizationReport r =
          marginalizeOldest(window_, links_, factors_, options_, sensors_.camera.T_IC);
      marginalized += r.features;
      ++states_marginalized_;
      moved += r.moved;
      prior_rank = r.prior_rank;
    } catch (const Error& e) {
      diverge(std::string("marginalization failed: ") + e.what(), tracks.t);
      return InputStatus::ok();
    }
    factors_.clear();  // they name blocks that are gone
  }
  set("marginalization_ms", msSince(t0));
  set("marginalized_features", marginalized);
  set("moved_features", moved);
  set("prior_rank", prior_rank);

  // Forget what no longer can be used: IMU before the oldest state, old dropped frames.
  const double t_oldest = window_.frames.begin()->second.t;
  auto keep_from = std::upper_bound(imu_.begin(), imu_.end(), t_oldest,
                                    [](double t, const ImuSample& s) { return t < s.t; });
  if (keep_from != imu_.begin()) --keep_from;
  imu_.erase(imu_.begin(), keep_from);
  while (!recent_.empty() &&
         (recent_.begin()->second.t <= t_oldest ||
          static_cast<int>(recent_.size()) > options_.promotion_frames))
    recent_.erase(recent_.begin());

  set("window_states", window_.frames.size());
  set("promoted_frames", promoted_);
  set("range_features_lost", range_lost_);
  set("imu_gaps", imu_gaps_);
  set("repropagations", repropagations_);
  set("features_dropped", dropped_);
  set("observations_dropped", dropped_observations_);
  return InputStatus::ok();
}

// A range feature is anchored at the image that created it, track_length − 1 images before
// this one (docs/frontend.md); that image is promoted to a keyframe, and put back into the
// window if it had been dropped.
void SlidingWindowEstimator::Impl::addRangeFeatures(const FrameTracks& mature,
                                                    uint64_t frame_index) {
  for (const Observation& o : mature.obs) {
    if (!o.is_range_feature || window_.features.count(o.track_id) ||
        window_.retired_tracks.count(o.track_id))
      continue;
    const uint64_t back = static_cast<uint64_t>(o.track_length - 1);
    const uint64_t creation = frame_index > back ? frame_index - back : 0;
    WindowFrame* anchor = nullptr;
    if (auto it = window_.frames.find(creation); it != window_.frames.end() && creation > 0) {
      anchor = &it->second;
    } else if (auto r = recent_.find(creation);
               r != recent_.end() && r->second.t > window_.frames.begin()->second.t) {
      WindowFrame promoted = r->second;
      promoted.keyframe = true;
      recent_.erase(r);
      anchor = &insertFrame(promoted);
      ++promoted_;
    }
    if (!anchor) {
      LOG(WARNING) << "sliding: range feature " << o.track_id << " created at image "
                   << creation << ", no longer in the window: not used";
      window_.retireForGood(o.track_id);
      ++range_lost_;
      continue;
    }
    anchor->keyframe = true;
    const RangeFeatureInit init =
        initRangeFeature(o.range, sensors_.lrf.sigma, beam_, builder_.pixelSigmaNormalized());
    if (!init.valid) {
      window_.retireForGood(o.track_id);
      ++range_lost_;
      continue;
    }
    WindowFeature wf;
    wf.track = o.track_id;
    wf.anchor = anchor->frame;
    wf.is_range_feature = true;
    wf.range = o.range;
    const Eigen::Vector3d v = init.feature.vector();
    std::copy(v.data(), v.data() + 3, wf.block);
    const auto seen = anchor->obs.find(o.track_id);
    wf.bearing_from_beam = seen == anchor->obs.end();
    wf.anchor_uv = wf.bearing_from_beam ? Eigen::Vector2d(v.x(), v.y()) : seen->second;
    window_.features.emplace(wf.track, wf);
  }
}

// Mature ordinary tracks fill the free slots, longest first, anchored at the oldest window
// state that saw them (not the one about to leave), with depth from depth_init. A track
// whose feature was marginalized comes back as a new feature from the images after its
// observations in the prior: at 12 km the image moves ~1 px/s, tracks outlive the window by
// minutes, and without this the window ran out of features 20 s into the scale test.
void SlidingWindowEstimator::Impl::addOrdinaryFeatures(const FrameTracks& mature) {
  int used = static_cast<int>(window_.features.size());
  std::vector<const Observation*> candidates;
  auto usedUpTo = [&](uint64_t track) -> uint64_t {  // newest image already used, 0: none
    const auto r = window_.retired_tracks.find(track);
    if (r == window_.retired_tracks.end()) return 0;
    return options_.readmit_tracks ? r->second : WindowState::kRetiredForGood;
  };
  for (const Observation& o : mature.obs)
    if (!o.is_range_feature && !window_.features.count(o.track_id) &&
        usedUpTo(o.track_id) != WindowState::kRetiredForGood)
      candidates.push_back(&o);
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Observation* a, const Observation* b) {
                     return a->track_length > b->track_length;
                   });
  const bool full = window_.numKeyframes() >= options_.window_size;
  for (const Observation* o : candidates) {
    if (used >= options_.max_features) break;
    WindowFrame* anchor = nullptr;
    int seen = 0;
    const uint64_t used_up_to = usedUpTo(o->track_id);
    for (auto it = window_.frames.upper_bound(used_up_to); it != window_.frames.end(); ++it) {
      if (full && it == window_.frames.begin()) continue;
      if (!it->second.obs.count(o->track_id)) continue;
      if (!anchor) anchor = &it->second;
      ++seen;
    }
    if (!anchor || seen < 2) continue;
    const Eigen::Vector2d uv = anchor->obs.at(o->track_id);
    const auto depth = initialInverseDepth(*anchor, uv);
    if (!depth || depth->rho < options_.min_inverse_depth) {
      window_.retireForGood(o->track_id);
      continue;
    }
    WindowFeature wf;
    wf.track = o->track_id;
    wf.anchor = anchor->frame;
    wf.block[0] = uv.x();
    wf.block[1] = uv.y();
    wf.block[2] = depth->rho;
    wf.anchor_uv = uv;
    wf.depth_prior = depth->prior;
    window_.features.emplace(wf.track, wf);
    ++used;
  }
}

bool SlidingWindowEstimator::Impl::solveAndRecover(double t) {
  // Re-preintegrate the links whose start biases moved past the thresholds.
  // In place: every cost function is built afresh below, none holds a stale copy.
  for (auto& [i, pre] : links_) {
    const NavState s = window_.frames.at(i).navState();
    if (pre->repropagateIfNeeded(s.b_g, s.b_a)) ++repropagations_;
  }
  FactorCounts counts;
  factors_ = builder_.build(window_, links_, &counts);
  // A feature whose depth estimate puts it behind a new camera makes the start point invalid,
  // and Ceres refuses to start (visual-only at 12 km: a depth of 880 m, after the camera had
  // descended 880 m). With none of its factors in the prior it goes with them, losing only
  // information; its track may return with a fresh depth. One feature per pass.
  while (const WindowFactor* invalid = firstInvalidFactor(window_, factors_)) {
    const auto feature = std::find_if(invalid->blocks.begin(), invalid->blocks.end(),
                                      [](const BlockRef& b) {
                                        return b.kind == BlockRef::Kind::kFeature;
                                      });
    // A feature the prior holds cannot go, but its observation by the newest state, which
    // no prior holds, can: with keyframe-only solves (solve_images) the newest state
    // is predicted over up to keyframe_max_interval, and at 200-600 m a point near the image
    // border may fall behind that prediction.
    const bool newest_observation = invalid->type == WindowFactor::Type::kReprojection &&
                                    invalid->blocks[1].id == window_.newest().frame &&
                                    window_.newest().obs.count(invalid->blocks[2].id) > 0;
    if (feature != invalid->blocks.end() && !droppable(feature->id) && newest_observation) {
      LOG(WARNING) << "sliding: t " << t << ": " << describeFactor(*invalid)
                   << " does not evaluate; the newest state's observation is dropped";
      window_.newest().obs.erase(invalid->blocks[2].id);
      ++dropped_observations_;
      factors_ = builder_.build(window_, links_, &counts);
      continue;
    }
    if (feature == invalid->blocks.end() || !droppable(feature->id)) {
      diverge("the solve cannot start: " + describeFactor(*invalid) + " does not evaluate", t);
      return false;
    }
    LOG(WARNING) << "sliding: t " << t << ": " << describeFactor(*invalid)
                 << " does not evaluate; the feature is dropped";
    // Its retired_tracks entry, if any, stays: observations in the prior are not reused.
    window_.features.erase(feature->id);
    ++dropped_;
    factors_ = builder_.build(window_, links_, &counts);
  }
  // A feature seen by no window state but its anchor (its other observations left with a
  // dropped non-keyframe), without a range or a depth prior, has no information on its
  // depth, and the newest state's covariance would be singular: it leaves, and may return
  // when seen again.
  std::set<uint64_t> informed;
  for (const WindowFactor& f : factors_)
    if (f.type == WindowFactor::Type::kReprojection ||
        f.type == WindowFactor::Type::kRangeFeature || f.type == WindowFactor::Type::kDepthPrior)
      informed.insert(f.blocks.back().id);
  bool unobserved = false;
  for (auto it = window_.features.begin(); it != window_.features.end();)
    if (!informed.count(it->first) && droppable(it->first)) {
      VLOG(1) << "sliding: t " << t << ": feature " << it->first << " without depth information";
      it = window_.features.erase(it);
      unobserved = true;
    } else {
      ++it;
    }
  if (unobserved) factors_ = builder_.build(window_, links_, &counts);
  auto problem = builder_.problem(window_, factors_);
  if (options_.lrf_mode == "facet" && options_.facet_chi2_probability < 1.0) {
    const auto t_gate = std::chrono::steady_clock::now();
    const FacetGateCounts gate = gateNewFacets(*problem, window_, &factors_, facet_gate_);
    if (gate.gated + gate.untestable > 0) {
      counts.range_facet -= gate.gated + gate.untestable;
      problem = builder_.problem(window_, factors_);
    }
    set("facets_gated", gate.gated);
    set("facet_gate_ms", msSince(t_gate));
  }

  ceres::Solver::Options so;
  so.linear_solver_type = options_.linear_solver == "sparse_schur"  ? ceres::SPARSE_SCHUR
                          : options_.linear_solver == "dense_schur" ? ceres::DENSE_SCHUR
                                                                    : ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  so.max_num_iterations = options_.max_iterations;
  if (options_.max_solver_time > 0.0) so.max_solver_time_in_seconds = options_.max_solver_time;
  so.num_threads = options_.num_threads;
  so.minimizer_progress_to_stdout = false;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  const auto t0 = std::chrono::steady_clock::now();
  ceres::Solve(so, problem.get(), &summary);
  set("solve_ms", msSince(t0));
  VLOG(1) << "sliding: t " << t << " " << summary.BriefReport();

  set("window_states", window_.frames.size());
  set("features", window_.features.size());
  set("range_features", window_.numRangeFeatures());
  set("factors", factors_.size());
  set("reprojection_factors", counts.reprojection);
  set("range_factors", counts.range_feature);
  set("facet_factors", counts.range_facet);
  set("facets_refused", counts.facets_refused);
  set("iterations", summary.iterations.size() > 0 ? summary.iterations.size() - 1 : 0);
  set("cost_before", summary.initial_cost);
  set("cost_after", summary.final_cost);

  if (!summary.IsSolutionUsable() || !std::isfinite(summary.final_cost)) {
    diverge("Ceres solve failed: " + summary.message, t);
    return false;
  }
  for (const auto& [id, f] : window_.frames)
    if (!Eigen::Map<const Eigen::VectorXd>(f.pose, 7).allFinite() ||
        !Eigen::Map<const Eigen::VectorXd>(f.speed_bias, 9).allFinite()) {
      diverge("non-finite state after the solve", t);
      return false;
    }

  const auto t1 = std::chrono::steady_clock::now();
  const NewestCovariance cov = newestStateCovariance(*problem, window_);
  set("covariance_ms", msSince(t1));
  if (!cov.ok) {
    diverge(cov.failure, t);
    return false;
  }
  const Matrix15& P = cov.covariance;
  if (std::sqrt(P.block<3, 3>(0, 0).trace()) > options_.max_position_sigma) {
    diverge("position sigma beyond max_position_sigma", t);
    return false;
  }
  const WindowFrame& newest = window_.newest();
  estimate_.state = newest.navState();
  estimate_.covariance = P;
  last_solved_ = SolvedState{newest.frame, P};
  return true;
}

SlidingWindowEstimator::SlidingWindowEstimator(const SlidingOptions& options,
                                               const SensorOptions& sensors)
    : impl_(std::make_unique<Impl>(options, sensors)) {}
SlidingWindowEstimator::~SlidingWindowEstimator() = default;

void SlidingWindowEstimator::initialize(const InitialState& prior) { impl_->initialize(prior); }
InputStatus SlidingWindowEstimator::addImu(const ImuSample& s) { return impl_->addImu(s); }
InputStatus SlidingWindowEstimator::addFrame(const FrameTracks& f) { return impl_->addFrame(f); }
StateEstimate SlidingWindowEstimator::estimate() const { return impl_->estimate(); }
EstimatorStatus SlidingWindowEstimator::status() const { return impl_->status(); }
FrameDiagnostics SlidingWindowEstimator::lastFrameDiagnostics() const {
  return impl_->lastFrameDiagnostics();
}
std::vector<NavState> SlidingWindowEstimator::windowStates() const {
  return impl_->windowStates();
}

const WindowState& SlidingWindowAccess::window(const SlidingWindowEstimator& e) {
  return e.impl_->window();
}
WindowState& SlidingWindowAccess::mutableWindow(SlidingWindowEstimator& e) {
  return e.impl_->window();
}
const ImuLinks& SlidingWindowAccess::imuLinks(const SlidingWindowEstimator& e) {
  return e.impl_->imuLinks();
}

}  // namespace sirvio

#pragma once

#include <string>

#include "core/config.h"
#include "factors/imu_preintegration.h"

// The "sliding:" section of a config file: every setting of the sliding-window smoother
// (docs/sliding_window.md). Names shared with the EKF's section (lrf_mode, depth_init,
// min_track_length) mean the same there.
namespace sirvio {

struct SlidingOptions {
  // Window and keyframes.
  int window_size = 10;                 // K keyframes kept in the window
  double keyframe_parallax_px = 10.0;   // mean parallax of common features to the last keyframe
  // s: a keyframe at least this often. At 12 km and 50 m/s the image moves 1.3 px/s and the
  // parallax rule never fires: 2 s gives the window 20 s and 27 px (0.5 s: 5 s and 6.5 px,
  // and the 200 s scale flight drifted to 24 m/s; docs/sliding_window.md, "Keyframes").
  double keyframe_max_interval = 2.0;
  int promotion_frames = 12;            // recent non-keyframes kept for range-feature promotion

  // Features.
  int max_features = 15;          // SLAM features in the window, range features first
  int min_track_length = 10;      // frames a track is seen in before it is used
  std::string robust_loss = "huber";  // huber | cauchy
  double robust_loss_scale = 2.0;     // in units of the whitened residual (σ)

  // LRF and feature depth.
  std::string lrf_mode = "range_feature";  // none | facet | range_feature
  // The range facet's 1-DOF χ² gate, xVIO's 95 % as the EKF's (1: no gate); each reading is
  // tested once, when its facet first enters a solve (backend_sliding/facet_gate.h).
  double facet_chi2_probability = 0.95;
  std::string depth_init = "default";      // default | pose_prior | lrf_plane | constant
  double ground_height = 0.0;              // m: z_W of the pose-prior plane
  double constant_inverse_depth = 1e-3;    // 1/m, depth_init constant
  double min_inverse_depth = 1e-6;         // 1/m: refuse features farther than 1/this
  // The planar depth of a new ordinary feature is a measurement, as in the EKF's state
  // augmentation: a prior factor with Civera's σ_ρ = depth_sigma_ratio·ρ on its anchor
  // (factors/plane_depth_prior_factor.h). Off, the plane gives only the starting value, and
  // between range features the scale rests on the marginalization prior alone
  // (docs/sliding_window.md, "Depth prior").
  bool depth_prior = true;
  double depth_sigma_ratio = 0.5;  // as ekf.depth_sigma_ratio

  // Solver.
  int max_iterations = 10;
  // s per solve; 0: none. A wall-clock budget makes results depend on the machine's load,
  // so by default the iteration count alone bounds a solve and the same input gives the
  // same numbers.
  double max_solver_time = 0.0;
  // dense_schur | sparse_schur | sparse_normal_cholesky. The reduced system of K = 10
  // states is 150 × 150 and nearly dense: Ceres' dense Schur measured fastest at 15 features
  // (bench/sliding_bench, docs/sliding_window.md, "Speed"), SuiteSparse's is level at 50.
  std::string linear_solver = "dense_schur";
  int num_threads = 1;
  // Which images are solved. every: each image with its observations (then dropped if no
  // keyframe). keyframes: only keyframes and images that promote one; any other image reports
  // the newest keyframe's solution carried forward by the IMU, its covariance propagated
  // (backend_sliding/predicted_covariance.h): one solve in 16 on the descents, the same
  // median errors and heavier tails. keyframes_after_first_window: every image until the
  // first state leaves the window, keyframes only from then on (docs/sliding_window.md,
  // "Keyframe-only solves").
  std::string solve_images = "every";
  bool solvesEveryImage() const { return solve_images == "every"; }

  // Marginalization.
  // on: marginalized factors take their Jacobians at the blocks' first estimates, the prior's
  // x_lin (OKVIS, Basalt); off: at the current estimate, as the EKF linearizes. auto: on
  // unless anchors move. A moved feature's change of variable is then taken at first
  // estimates of different ages (the feature's from one marginalization, its old and new
  // anchors' from others), and the prior is built at a point no estimate ever held: on the
  // first 6 Monte Carlo descents with range features 4 diverged with FEJ, 0 without
  // (docs/sliding_window.md, "Features whose anchor leaves").
  std::string first_estimate_jacobians = "auto";  // auto | on | off
  // The window's own factors also take their Jacobians at the first estimates of the blocks
  // in the prior, residuals at the current values (Basalt; factors/first_estimate_cost.h).
  bool first_estimate_window = false;
  // A still-tracked feature whose anchor leaves keeps its block, anchored at the next
  // keyframe that sees it, with the information of the leaving state's factors in the prior
  // (OpenVINS, Basalt, and the EKF's SLAM features); else it is marginalized with the state
  // and retires (its track may come back, readmit_tracks). auto (the default): on with range
  // features, whose long tracks hold the attitude at 12 km (the scale test passes on 8 of 9
  // seeds kept; retiring, seeds 2, 3 and 4 failed); off without the LRF, where moved anchors
  // give the prior scale information nothing measures (σ_ε 0.08 against 0.16), and with the
  // facet (on 6 descents NEES_v 94 kept against 16 retiring). docs/sliding_window.md,
  // "Features whose anchor leaves".
  std::string keep_tracked_features = "auto";  // auto | on | off
  // A track whose feature retired with its anchor may return as a new feature, from the
  // images after those whose observations went into the prior (nothing counted twice).
  bool readmit_tracks = true;
  // Relative pivot of the column-scaled QR below which a marginalized direction counts as
  // unobserved. Small: at 12 km the global position's information is 1e-8 of a pose
  // column's, and it must survive.
  double marginalization_rank_tolerance = 1e-12;
  PreintegrationOptions preintegration;

  // Divergence: a newest-state position step or covariance beyond these is divergence.
  double max_position_sigma = 1e5;  // m
  // s: the longest IMU interval bridged by holding the last reading; a longer gap stops the
  // smoother (as ekf.max_imu_gap stops the EKF), and a frame this long after the last IMU
  // sample is refused.
  double max_imu_gap = 1.0;

  bool keepsTrackedFeatures() const {
    if (keep_tracked_features != "auto") return keep_tracked_features == "on";
    return lrf_mode == "range_feature";
  }
  bool firstEstimateJacobians() const {
    if (first_estimate_jacobians != "auto") return first_estimate_jacobians == "on";
    return !keepsTrackedFeatures();
  }

  // The depth initialization in effect: pose_prior without LRF, lrf_plane with it.
  std::string depthInit() const {
    if (depth_init != "default") return depth_init;
    return lrf_mode == "none" ? "pose_prior" : "lrf_plane";
  }

  template <class V>
  void visit(V& v) {
    v.field("window_size", window_size, "keyframes in the window (K)", Check::atLeast(2));
    v.field("keyframe_parallax_px", keyframe_parallax_px,
            "mean parallax to the last keyframe that makes a keyframe, px", Check::positive());
    v.field("keyframe_max_interval", keyframe_max_interval,
            "s between keyframes at most", Check::positive());
    v.field("promotion_frames", promotion_frames,
            "recent non-keyframes kept to promote a range feature's creation frame",
            Check::atLeast(0));
    v.field("max_features", max_features, "SLAM features, range features first",
            Check::atLeast(0));
    v.field("min_track_length", min_track_length, "frames before a track is used",
            Check::atLeast(1));
    v.field("robust_loss", robust_loss, "huber | cauchy", Check::oneOf({"huber", "cauchy"}));
    v.field("robust_loss_scale", robust_loss_scale, "robust loss scale, in sigmas",
            Check::positive());
    v.field("lrf_mode", lrf_mode, "none | facet | range_feature",
            Check::oneOf({"none", "facet", "range_feature"}));
    v.field("facet_chi2_probability", facet_chi2_probability,
            "range-facet chi-square gate probability (xVIO: 0.95; 1: no gate)",
            Check{0.0, 1.0, true, false, {}});
    v.field("depth_init", depth_init,
            "default (pose_prior without LRF, lrf_plane with) | pose_prior | lrf_plane | constant",
            Check::oneOf({"default", "pose_prior", "lrf_plane", "constant"}));
    v.field("ground_height", ground_height, "z_W of the pose-prior ground plane, m");
    v.field("constant_inverse_depth", constant_inverse_depth, "1/m for depth_init constant",
            Check::positive());
    v.field("min_inverse_depth", min_inverse_depth, "1/m; farther features are refused",
            Check::positive());
    v.field("depth_prior", depth_prior,
            "a new feature's plane depth enters as a prior factor (else: a starting value)");
    v.field("depth_sigma_ratio", depth_sigma_ratio, "sigma_rho / rho of the depth prior",
            Check::positive());
    v.field("max_iterations", max_iterations, "solver iterations per frame", Check::atLeast(1));
    v.field("max_solver_time", max_solver_time, "s per solve, 0: no wall-clock budget",
            Check::nonNegative());
    v.field("linear_solver", linear_solver,
            "sparse_normal_cholesky | sparse_schur | dense_schur",
            Check::oneOf({"sparse_normal_cholesky", "sparse_schur", "dense_schur"}));
    v.field("num_threads", num_threads, "solver threads", Check::atLeast(1));
    v.field("solve_images", solve_images,
            "every | keyframes | keyframes_after_first_window: which images are solved (the "
            "others report the IMU prediction)",
            Check::oneOf({"every", "keyframes", "keyframes_after_first_window"}));
    v.field("first_estimate_jacobians", first_estimate_jacobians,
            "auto | on | off (auto: on unless anchors move): marginalize at the blocks' "
            "first linearization point",
            Check::oneOf({"auto", "on", "off"}));
    v.field("first_estimate_window", first_estimate_window,
            "the window's factors take their Jacobians at the first estimates of prior blocks");
    v.field("keep_tracked_features", keep_tracked_features,
            "auto | on | off (auto: on with range features): a tracked feature whose anchor "
            "leaves moves its anchor to the next keyframe",
            Check::oneOf({"auto", "on", "off"}));
    v.field("readmit_tracks", readmit_tracks,
            "a retired feature's track may return as a new feature from later images");
    v.field("marginalization_rank_tolerance", marginalization_rank_tolerance,
            "relative QR pivot below which a marginalized direction is unobserved",
            Check::positive());
    v.section("preintegration", preintegration);
    v.field("max_position_sigma", max_position_sigma,
            "m; a newest-state position sigma beyond this is divergence", Check::positive());
    v.field("max_imu_gap", max_imu_gap, "s, longest IMU interval bridged", Check::positive());
  }
};

}  // namespace sirvio

#pragma once

#include <string>

#include "core/config.h"

// The "ekf:" section of a config file (docs/ekf.md). Defaults are the paper's xVIO setup.
namespace sirvio {

struct EkfOptions {
  int n_poses_max = 10;          // camera-time IMU pose clones in the window
  int n_slam_features_max = 15;  // SLAM features (α, β, ρ) in the state, range features included
  int min_track_length = 10;     // frames before a track may become a SLAM feature
  // none: visual-only; facet: xVIO's range-facet update; range_feature: the paper's method.
  std::string lrf_mode = "range_feature";
  // Inverse depth of a new ordinary feature: pose_prior (ground plane at ground_height_W,
  // through the estimated altitude), lrf_plane (horizontal plane through the LRF hit point),
  // constant (rho0, sigma_rho), or "default": pose_prior for lrf_mode none, lrf_plane otherwise.
  std::string depth_init = "default";
  double ground_height_W = 0.0;  // m, the pose_prior plane's height in W
  double rho0 = 0.001;           // 1/m, constant initialization
  double sigma_rho = 0.0005;     // 1/m, constant initialization
  // Civera 2008: σ_ρ = depth_sigma_ratio·ρ for planar initializations; 0.5 puts the 95%
  // region's far end (ρ − 2σ_ρ) at infinity.
  double depth_sigma_ratio = 0.5;
  // Per-feature SLAM χ² gate. A gate is for outliers: at 0.95 it also rejects one inlier in
  // 20, and those are the observations that disagree most with the current estimate, so the
  // state stops moving while P keeps shrinking (docs/ekf.md, "Consistency": on runs 0-4 of
  // the feature-level Monte Carlo, velocity NEES 12.8 -> 3.6; the worst runs stay bad).
  double chi2_probability = 0.999;
  // The range facet's 1-DOF gate: xVIO's 95 %, kept for the baseline (with a 20 % scale error
  // it rejects every facet; the issue asks that this shows).
  double facet_chi2_probability = 0.95;
  int iekf_iter = 1;               // iterated EKF iterations per update (1: plain EKF)
  double max_imu_gap = 0.1;        // s; a longer interval between IMU samples is refused
  // 1/m; a SLAM feature whose updated ρ leaves [min_rho, max_rho] is dropped from the state
  double min_rho = 1e-6;  // at or below it the point is at infinity or behind its anchor
  double max_rho = 10.0;  // closer than 0.1 m to its anchor camera is not a scene point

  template <class V>
  void visit(V& v) {
    v.field("n_poses_max", n_poses_max, "IMU pose clones in the window", Check::atLeast(2));
    v.field("n_slam_features_max", n_slam_features_max, "SLAM features in the state",
            Check::atLeast(0));
    v.field("min_track_length", min_track_length, "frames before a track becomes a feature",
            Check::atLeast(1));
    v.field("lrf_mode", lrf_mode, "none | facet | range_feature",
            Check::oneOf({"none", "facet", "range_feature"}));
    v.field("depth_init", depth_init,
            "default | pose_prior | lrf_plane | constant (default: pose_prior without LRF, "
            "lrf_plane with it)",
            Check::oneOf({"default", "pose_prior", "lrf_plane", "constant"}));
    v.field("ground_height_W", ground_height_W, "m, pose_prior ground plane height in W");
    v.field("rho0", rho0, "1/m, constant depth initialization", Check::positive());
    v.field("sigma_rho", sigma_rho, "1/m, constant depth initialization", Check::positive());
    v.field("depth_sigma_ratio", depth_sigma_ratio, "sigma_rho / rho of planar initializations",
            Check::positive());
    v.field("chi2_probability", chi2_probability, "SLAM update chi-square gate probability",
            Check{0.0, 1.0, true, true, {}});
    v.field("facet_chi2_probability", facet_chi2_probability,
            "range-facet chi-square gate probability (xVIO: 0.95)", Check{0.0, 1.0, true, true, {}});
    v.field("iekf_iter", iekf_iter, "iterated EKF iterations (1: EKF)", Check::atLeast(1));
    v.field("max_imu_gap", max_imu_gap, "s, longest IMU interval bridged", Check::positive());
    v.field("min_rho", min_rho, "1/m, smallest valid inverse depth (smaller: feature dropped)",
            Check::positive());
    v.field("max_rho", max_rho, "1/m, largest valid inverse depth (larger: feature dropped)",
            Check::positive());
  }

  // The depth initialization in effect: depth_init, or the paper's choice for lrf_mode.
  std::string effectiveDepthInit() const;
};

}  // namespace sirvio

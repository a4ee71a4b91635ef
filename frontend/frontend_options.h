#pragma once

#include <cstdint>

#include "core/config.h"

// The "frontend" section of a config file. Defaults follow xVIO (paper, "Feature tracking
// and EKF-SLAM update") and the paper's range-feature selector (9×9 window, Fig. 7).
namespace sirvio {

// Online range-feature selection (paper, "Online range-features initialization").
struct SelectorOptions {
  int window = 9;            // w×w window of the spatial gradient matrix G
  double threshold = 400.0;  // condition (1): λ_min(G) must exceed this, (grey level/px)²
  int lookahead = 5;         // condition (2): N, the score must beat each of the next N
  double min_separation_px = 20.0;  // no new range feature this close to a live one
  bool enabled = true;

  template <class V>
  void visit(V& v) {
    v.field("window", window, "odd window size of G around the LRF pixel", Check::atLeast(3));
    v.field("threshold", threshold,
            "min eigenvalue of G (gradients in grey levels per pixel) to create a range feature",
            Check::nonNegative());
    v.field("lookahead", lookahead, "N: the score must exceed each of the next N scores",
            Check::between(1, 100));
    v.field("min_separation_px", min_separation_px,
            "a triggered frame creates no range feature within this distance (in the present "
            "image) of a live range feature: on the falling side of a score peak the LRF still "
            "sees the same ground",
            Check::nonNegative());
    v.field("enabled", enabled, "create range features from LRF readings");
  }
};

// Template re-alignment against KLT drift under zoom (frontend/template_aligner.h; ECC,
// Evangelidis & Psarakis 2008).
struct DriftCorrectionOptions {
  bool enabled = true;
  int patch_size = 21;        // template side, pixels (odd): the KLT window
  int every_frames = 20;      // align a track at least this often
  double scale_step = 1.02;   // ... and whenever the image scale changed this much since
  int max_per_frame = 15;     // alignments per image at most, the most overdue first
  double min_correlation = 0.8;  // ECC correlation below this drops the track
  double max_shift_px = 1.5;  // an alignment moving the track further drops it
  double max_scale = 1.75;    // a track whose warp scale since detection exceeds this retires
  int margin_px = 6;          // search margin of the ECC region around the template footprint
  int max_iterations = 30;
  double epsilon = 1e-3;      // ECC stops when the correlation changes less than this
  int gauss_filter_size = 5;  // Gaussian pre-smoothing of template and image (odd)

  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled, "re-align each track to its detection patch with affine ECC");
    v.field("patch_size", patch_size, "template side, pixels (odd)", Check::between(7, 101));
    v.field("every_frames", every_frames, "align a track at least every this many images",
            Check::atLeast(1));
    v.field("scale_step", scale_step,
            "also align a track once the image scale changed by this factor since its last "
            "alignment (from the least-squares similarity of the tracks between images)",
            Check::atLeast(1.0));
    v.field("max_per_frame", max_per_frame,
            "alignments per image at most (bounds the cost); the most overdue tracks go first, "
            "the others wait",
            Check::atLeast(1));
    v.field("min_correlation", min_correlation,
            "ECC correlation below this drops the track: it no longer looks like its template",
            Check::between(-1.0, 1.0));
    v.field("max_shift_px", max_shift_px,
            "an alignment moving a track further than this from KLT drops it", Check::positive());
    v.field("max_scale", max_scale,
            "a track whose aligned warp has grown by more than this factor since detection "
            "(sqrt of its determinant) is retired: template matching loses accuracy there",
            Check::atLeast(1.0));
    v.field("margin_px", margin_px, "search margin around the template footprint, pixels",
            Check::between(1, 64));
    v.field("max_iterations", max_iterations, "ECC iterations", Check::atLeast(1));
    v.field("epsilon", epsilon, "ECC stops when the correlation changes less than this",
            Check::positive());
    v.field("gauss_filter_size", gauss_filter_size, "Gaussian pre-smoothing of template and image before ECC (odd, 1 = none)",
            Check::between(1, 15));
  }
};

struct FrontendOptions {
  int fast_threshold = 20;  // xVIO default
  int grid_rows = 4;
  int grid_cols = 5;
  int max_features = 150;  // ordinary features; range features come on top
  double min_distance_px = 10.0;
  double border_px = 12.0;
  int pyramid_levels = 3;  // levels above the full-resolution image
  int window_size = 21;
  int max_iterations = 30;
  double epsilon = 0.01;
  double forward_backward_threshold_px = 0.5;
  double ransac_threshold_px = 0.3;
  double ransac_confidence = 0.99;
  uint64_t ransac_seed = 1;
  int min_track_length = 10;
  SelectorOptions selector;
  DriftCorrectionOptions drift_correction;

  template <class V>
  void visit(V& v) {
    v.field("fast_threshold", fast_threshold, "FAST intensity threshold", Check::between(1, 255));
    v.field("grid_rows", grid_rows, "detection tiles, vertically", Check::between(1, 64));
    v.field("grid_cols", grid_cols, "detection tiles, horizontally", Check::between(1, 64));
    v.field("max_features", max_features, "ordinary tracks kept at most", Check::atLeast(1));
    v.field("min_distance_px", min_distance_px, "new corners keep this far from tracks",
            Check::nonNegative());
    v.field("border_px", border_px, "tracks closer to the image edge are dropped",
            Check::nonNegative());
    v.field("pyramid_levels", pyramid_levels, "KLT pyramid levels above full resolution",
            Check::between(0, 8));
    v.field("window_size", window_size, "KLT window, pixels", Check::atLeast(5));
    v.field("max_iterations", max_iterations, "KLT iterations per level", Check::atLeast(1));
    v.field("epsilon", epsilon, "KLT convergence, pixels", Check::positive());
    v.field("forward_backward_threshold_px", forward_backward_threshold_px,
            "max distance after tracking forward then back", Check::positive());
    v.field("ransac_threshold_px", ransac_threshold_px, "epipolar inlier distance, pixels",
            Check::positive());
    v.field("ransac_confidence", ransac_confidence, "RANSAC confidence",
            Check{0.0, 1.0, true, true, {}});
    v.field("ransac_seed", ransac_seed, "seed of the rotation-aided RANSAC sampler");
    v.field("min_track_length", min_track_length,
            "frames a track needs before it is offered to a back-end", Check::atLeast(1));
    v.section("selector", selector);
    v.section("drift_correction", drift_correction);
  }

  // Checks the constraints a Check cannot express (odd windows and patches); throws Error naming source.
  void validate(const std::string& source = "frontend options") const;
};

}  // namespace sirvio

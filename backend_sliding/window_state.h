#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <unordered_map>
#include <vector>

#include "core/types.h"
#include "factors/imu_preintegration.h"
#include "factors/marginalization_prior.h"
#include "factors/parameter_ids.h"
#include "factors/plane_depth_prior_factor.h"

// The smoother's window: the states (keyframes, and the newest frame while it is not yet
// known to be one), the SLAM features and the marginalization prior, all keyed by the typed
// ids of factors/parameter_ids.h. Parameter blocks live inside std::map nodes, whose
// addresses stay put while other entries come and go, so a ceres::Problem built on them
// stays valid for the whole solve.
namespace sirvio {

using Vector7 = Eigen::Matrix<double, 7, 1>;

// One state of the window: the IMU pose [p q] (PoseManifold) and [v b_g b_a] at an image.
struct WindowFrame {
  uint64_t frame = 0;  // image index (counts every image given, so track lengths map to it)
  double t = 0.0;
  bool keyframe = false;
  double pose[7];
  double speed_bias[9];
  // Every track seen in this image (used or not): a track that matures later is anchored
  // at the oldest window frame that saw it, with all its window observations.
  std::unordered_map<uint64_t, Eigen::Vector2d> obs;
  std::optional<double> range;  // the LRF reading at this image
  // Its range facet went into the prior (with a vertex feature that left): the reading is
  // used, and no new facet is built from it.
  bool facet_in_prior = false;
  // The χ² gate's verdict on its reading (backend_sliding/facet_gate.h): a gated reading is
  // never used, an accepted one enters every solve as a facet.
  enum class FacetGate { kUntested, kAccepted, kGated };
  FacetGate facet_gate = FacetGate::kUntested;
  // First-estimate linearization points, set when a block first enters a Schur-complement
  // prior; marginalizations linearize every factor at these (OKVIS, Basalt).
  std::optional<Vector7> pose_lin;
  std::optional<Vector9> speed_bias_lin;

  NavState navState() const;
  void setNavState(const NavState& s);
};

// An anchored inverse-depth feature (α, β, ρ) at window frame `anchor`.
struct WindowFeature {
  uint64_t track = 0;
  uint64_t anchor = 0;
  double block[3];
  bool is_range_feature = false;
  double range = 0.0;  // LRF range of a range feature at its anchor (creation) frame
  // The depth prior of a new ordinary feature (factors/plane_depth_prior_factor.h), on its
  // first anchor; empty for range features and for depth_init constant.
  std::optional<PlaneDepthPrior> depth_prior;
  // Its anchor moved once its first anchor left: the factors measured at the first anchor
  // (the range factor, from its camera; the depth prior, on its attitude) are in the prior
  // since.
  bool first_anchor_factors_in_prior = false;
  // A range feature whose creation image carried no observation of it (the front-end's
  // look-ahead): its anchor bearing is the LRF beam's, constrained with the pixel σ.
  bool bearing_from_beam = false;
  Eigen::Vector2d anchor_uv = Eigen::Vector2d::Zero();
  // The first-estimate linearization point of (α, β, ρ) in the current anchor, once the
  // feature belongs to a prior; a change of anchor maps it with the point.
  std::optional<Eigen::Vector3d> block_lin;
};

// A parameter block of the window, by what it is.
struct BlockRef {
  enum class Kind { kPose, kSpeedBias, kFeature };
  Kind kind = Kind::kPose;
  uint64_t id = 0;  // frame for poses and speed-biases, track for features

  static BlockRef pose(uint64_t frame) { return {Kind::kPose, frame}; }
  static BlockRef speedBias(uint64_t frame) { return {Kind::kSpeedBias, frame}; }
  static BlockRef feature(uint64_t track) { return {Kind::kFeature, track}; }
  PriorBlock priorBlock() const {
    if (kind == Kind::kPose) return PriorBlock::pose();
    return PriorBlock::euclidean(kind == Kind::kSpeedBias ? 9 : 3);
  }
  bool operator<(const BlockRef& o) const {
    return kind != o.kind ? kind < o.kind : id < o.id;
  }
  bool operator==(const BlockRef& o) const { return kind == o.kind && id == o.id; }
};

// The prior over window blocks: the InitialState's Gaussian at first, then each Schur
// complement of a marginalization.
struct WindowPrior {
  std::shared_ptr<const MarginalizationPrior> prior;
  std::vector<BlockRef> blocks;  // in the prior's block order
};

// The one place where the error-state order of core/types.h, [δp δv δθ δb_g δb_a], meets
// the block tangent order of a state, [δp δθ] (pose) then [δv δb_g δb_a] (speed-bias).
// blockTangentIndex(i) is the tangent index of error-state index i.
int blockTangentIndex(int error_index);
// P (or H) in error-state order → the same matrix in block tangent order, and back.
Matrix15 errorToBlockOrder(const Matrix15& M);
Matrix15 blockToErrorOrder(const Matrix15& M);

struct WindowState {
  std::map<uint64_t, WindowFrame> frames;        // by image index, oldest first
  std::map<uint64_t, WindowFeature> features;    // by track id
  std::optional<WindowPrior> prior;
  // Tracks that left the window or were refused, with the newest image whose observation of
  // them is used (in a factor or the prior): an ordinary feature marginalized with its anchor
  // may come back as a new feature from the later images alone (sliding.readmit_tracks);
  // a refused track or a range feature (its one reading) is kRetiredForGood.
  static constexpr uint64_t kRetiredForGood = std::numeric_limits<uint64_t>::max();
  std::map<uint64_t, uint64_t> retired_tracks;
  void retireForGood(uint64_t track) { retired_tracks[track] = kRetiredForGood; }

  double* block(const BlockRef& b);
  // The value a marginalization linearizes a block at: its first estimate when it has one
  // and `fej` is on, its current value otherwise.
  Eigen::VectorXd linearizationValue(const BlockRef& b, bool fej);
  // Its first estimate, or nothing before it enters a prior.
  std::optional<Eigen::VectorXd> firstEstimate(const BlockRef& b) const;
  void setLinearizationPoint(const BlockRef& b, const Eigen::VectorXd& x_lin);
  bool contains(const BlockRef& b) const;

  const WindowFrame& newest() const { return frames.rbegin()->second; }
  WindowFrame& newest() { return frames.rbegin()->second; }
  int numKeyframes() const;
  int numRangeFeatures() const;
};

}  // namespace sirvio

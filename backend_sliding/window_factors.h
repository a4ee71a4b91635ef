#pragma once

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "backend_sliding/sliding_options.h"
#include "backend_sliding/window_state.h"
#include "core/lrf_beam.h"
#include "core/sensor_options.h"
#include "factors/imu_preintegration.h"

// The factors of the window, built afresh for each solve from the window state, with
// explicit ownership (shared_ptr; the ceres::Problem takes none): the prior, one IMU factor
// per pair of consecutive states, the visual factors of every feature, and the LRF factors of
// the configured lrf_mode. The same list feeds the solver, the marginalization and the
// covariance recovery, so the three always see one problem.
namespace sirvio {

struct WindowFactor {
  enum class Type { kPrior, kImu, kReprojection, kAnchor, kRangeFeature, kRangeFacet, kDepthPrior };
  Type type = Type::kPrior;
  std::shared_ptr<ceres::CostFunction> cost;
  std::shared_ptr<ceres::LossFunction> loss;  // may be null
  std::vector<BlockRef> blocks;
};

// The first factor that does not evaluate at the window's current values (a reprojection
// behind its camera, a stale preintegration), or null. Ceres refuses to start from such a
// point.
const WindowFactor* firstInvalidFactor(WindowState& window,
                                       const std::vector<WindowFactor>& factors);
// E.g. "reprojection (pose 1, pose 158, track 6)".
std::string describeFactor(const WindowFactor& factor);

// Preintegrations between consecutive window states, keyed by the earlier state's frame.
using ImuLinks = std::map<uint64_t, std::shared_ptr<ImuPreintegration>>;

struct FactorCounts {
  int imu = 0, reprojection = 0, range_feature = 0, range_facet = 0, facets_refused = 0,
      depth_prior = 0;
};

class WindowFactorBuilder {
 public:
  WindowFactorBuilder(const SlidingOptions& options, const SensorOptions& sensors);

  std::vector<WindowFactor> build(WindowState& window, const ImuLinks& links,
                                  FactorCounts* counts) const;

  // A ceres::Problem over the factors, PoseManifold on every pose block.
  std::unique_ptr<ceres::Problem> problem(WindowState& window,
                                          const std::vector<WindowFactor>& factors) const;

  double pixelSigmaNormalized() const { return sigma_uv_; }
  const LrfBeam& beam() const { return beam_; }

 private:
  void addFeatureFactors(WindowState& window, const WindowFeature& f,
                         std::vector<WindowFactor>* out, FactorCounts* counts) const;
  void addFacetFactors(WindowState& window, std::vector<WindowFactor>* out,
                       FactorCounts* counts) const;

  SlidingOptions options_;
  SensorOptions sensors_;
  PinholeCamera camera_;
  LrfBeam beam_;
  double sigma_uv_;
  std::shared_ptr<ceres::LossFunction> loss_;
  std::shared_ptr<ceres::Manifold> pose_manifold_;
};

}  // namespace sirvio

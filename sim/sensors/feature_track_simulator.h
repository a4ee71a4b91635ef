#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "core/config.h"
#include "core/pinhole_camera.h"
#include "core/sensor_options.h"
#include "core/types.h"
#include "sim/sensors/simulation_seeds.h"
#include "sim/terrain/terrain.h"

// Feature-level mode (issue 3): what an ideal front-end would output, without rendering.
// Points on the terrain surface are projected into each frame with Gaussian pixel noise and
// tracked while they stay in the image, in front of the camera and unoccluded by the terrain;
// lost tracks are replaced to keep about num_features; a range feature is created at the
// terrain point under the LRF beam, carrying the LRF range, as the front-end's selector does.
namespace sirvio::sim {

// The "sim.features" section.
struct FeatureTrackOptions {
  int num_features = 150;            // ordinary tracks kept alive
  double min_pixel_distance = 15.0;  // between a new feature and any tracked one, px
  double border = 8.0;               // px kept free at the image border
  double range_feature_rate_hz = 1.0;  // new range features per second (0: none)
  int max_range_features = 3;          // alive at once (0: no limit), as a SLAM cap would
  double occlusion_tolerance = 0.5;  // m, plus 1e-4 of the distance, for the visibility ray

  template <class V>
  void visit(V& v) {
    v.field("num_features", num_features, "ordinary tracks kept alive", Check::atLeast(0));
    v.field("min_pixel_distance", min_pixel_distance, "px between features",
            Check::nonNegative());
    v.field("border", border, "px kept free at the image border", Check::nonNegative());
    v.field("range_feature_rate_hz", range_feature_rate_hz,
            "range features per second (0: none)", Check::nonNegative());
    v.field("max_range_features", max_range_features,
            "range features alive at once (0: no limit)", Check::atLeast(0));
    v.field("occlusion_tolerance", occlusion_tolerance,
            "m (plus 1e-4 of the distance) a visibility ray may fall short", Check::positive());
  }
};

class FeatureTrackSimulator {
 public:
  // Pixel noise σ is sensors.camera.pixel_noise_sigma (0 when `noise` is false); the camera,
  // T_IC and the beam (T_CL) come from `sensors` too.
  FeatureTrackSimulator(std::shared_ptr<const Terrain> terrain, const SensorOptions& sensors,
                        const FeatureTrackOptions& options, uint64_t seed, bool noise = true);

  // The tracks of the frame at time t seen from IMU pose T_WI; `range` is the LRF reading
  // at this frame, if any (copied into FrameTracks::range, and needed for a range feature).
  FrameTracks step(double t, const Eigen::Isometry3d& T_WI,
                   const std::optional<RangeSample>& range);

  // A track's terrain point (ground truth, for tests and evaluation).
  struct Track {
    uint64_t id = 0;
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
    int length = 0;
    bool is_range_feature = false;
    double range = 0.0;
  };
  const std::vector<Track>& tracks() const { return tracks_; }

  // True when p_W is in front of the camera, projects inside the image (minus `border`) and
  // no terrain lies between the camera and p_W; uv receives the true pixel.
  bool visible(const Eigen::Isometry3d& T_WC, const Eigen::Vector3d& p_W,
               Eigen::Vector2d* uv) const;

 private:
  Observation observe(const Track& track, const Eigen::Vector2d& uv_true);
  bool farFromOthers(const Eigen::Vector2d& uv, const std::vector<Eigen::Vector2d>& taken) const;

  std::shared_ptr<const Terrain> terrain_;
  PinholeCamera camera_;
  Eigen::Isometry3d T_IC_;
  Eigen::Isometry3d T_CL_;
  double max_range_;
  FeatureTrackOptions options_;
  double pixel_sigma_;
  std::mt19937_64 point_rng_;
  GaussianSource pixel_noise_;
  std::vector<Track> tracks_;
  uint64_t next_id_ = 0;
  std::optional<double> next_range_feature_t_;
};

}  // namespace sirvio::sim

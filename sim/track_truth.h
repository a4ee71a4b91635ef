#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <vector>

#include "core/pinhole_camera.h"
#include "core/types.h"
#include "sim/render/terrain_renderer.h"

namespace sirvio::sim {

// The true error of front-end tracks on a simulated sequence: a track's first observation is
// cast to the terrain point its pixel shows (on the full-detail surface, the static world the
// images approximate), and every later observation is compared with that point's projection
// under the true camera pose. Range features are left out: they enter with a history whose first
// pixel the caller does not see (docs/frontend.md).
class TrackTruth {
 public:
  struct Error {
    double t = 0.0;
    uint64_t track_id = 0;
    int track_length = 0;
    double pixels = 0.0;  // |observed − true projection|
  };
  struct Summary {
    size_t tracks = 0, observations = 0;  // ordinary tracks with a terrain point; later obs.
    double median = 0.0, p95 = 0.0, max = 0.0;  // pixels
    size_t observations_over_3px = 0, tracks_over_3px = 0;
  };

  TrackTruth(const TerrainRenderer& renderer, const PinholeCamera& camera);

  // One image: its tracks, their pixels (FeatureTracker::lastPixels()) and the true T_WC.
  // Returns the errors of this image's observations.
  std::vector<Error> observe(const FrameTracks& tracks, const std::vector<Eigen::Vector2d>& pixels,
                             const Eigen::Isometry3d& T_WC);

  Summary summary() const;

 private:
  const TerrainRenderer& renderer_;
  PinholeCamera camera_;
  std::map<uint64_t, Eigen::Vector3d> points_W_;  // each track's first-frame terrain point
  std::vector<double> errors_;
  std::map<uint64_t, double> worst_;  // per track
};

}  // namespace sirvio::sim

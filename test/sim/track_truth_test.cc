#include "sim/track_truth.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/sensor_options.h"
#include "sim/terrain/flat_terrain.h"
#include "test/support/sim_test_scenes.h"

namespace sirvio::sim {
namespace {

using testing::nadir;

FrameTracks frame(double t, const std::vector<std::pair<uint64_t, int>>& id_length) {
  FrameTracks f;
  f.t = t;
  for (const auto& [id, length] : id_length) {
    Observation o;
    o.track_id = id;
    o.track_length = length;
    f.obs.push_back(o);
  }
  return f;
}

TEST(TrackTruth, MeasuresHowFarEachTrackIsFromItsFirstTerrainPoint) {
  const auto flat = std::make_shared<FlatTerrain>(0.0, 10000.0);
  const TerrainRenderer renderer(flat, RenderOptions{});
  const PinholeCamera camera = CameraOptions{}.camera();
  TrackTruth truth(renderer, camera);
  // Frame 0 at 1000 m: two tracks begin at pixels whose ground points are known.
  const Eigen::Isometry3d T0 = nadir({0, 0, 1000}), T1 = nadir({10, 0, 900});
  const std::vector<Eigen::Vector2d> px0 = {{320, 240}, {100, 50}};
  EXPECT_TRUE(truth.observe(frame(0.0, {{1, 1}, {2, 1}}), px0, T0).empty());
  // Frame 1: track 1 sits on its point's true projection, track 2 two pixels off it.
  std::vector<Eigen::Vector2d> px1(2);
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d b = camera.unproject(px0[i]);
    const Eigen::Vector3d p_W = T0 * (b * (1000.0 / b.z()));
    ASSERT_TRUE(camera.project(T1.inverse() * p_W, &px1[i]));
  }
  px1[1] += Eigen::Vector2d(1.2, -1.6);
  const auto errors = truth.observe(frame(0.1, {{1, 2}, {2, 2}}), px1, T1);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_NEAR(errors[0].pixels, 0.0, 1e-9);
  EXPECT_NEAR(errors[1].pixels, 2.0, 1e-9);
  EXPECT_EQ(errors[1].track_id, 2u);
  // Frame 2: track 2 drifts past 3 px; a track born before the first frame is not judged.
  px1[1] += Eigen::Vector2d(3.0, 0.0);
  EXPECT_EQ(truth.observe(frame(0.2, {{1, 3}, {2, 3}, {7, 40}}),
                          {px1[0], px1[1], Eigen::Vector2d(5, 5)}, T1)
                .size(),
            2u);
  const TrackTruth::Summary s = truth.summary();
  EXPECT_EQ(s.tracks, 2u);
  EXPECT_EQ(s.observations, 4u);
  EXPECT_EQ(s.observations_over_3px, 1u);
  EXPECT_EQ(s.tracks_over_3px, 1u);
  EXPECT_GT(s.max, 3.0);
  EXPECT_THROW(truth.observe(frame(0.3, {{1, 4}}), {}, T1), Error);
}

}  // namespace
}  // namespace sirvio::sim

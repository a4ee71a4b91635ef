#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/config.h"
#include "core/sensor_options.h"
#include "core/time.h"
#include "core/types.h"
#include "sim/render/render_options.h"
#include "sim/sensors/feature_track_simulator.h"
#include "sim/sensors/image_noise.h"
#include "sim/sensors/imu_model.h"
#include "sim/sensors/lrf_model.h"
#include "sim/sensors/trajectory.h"
#include "sim/terrain/terrain.h"
#include "sim/terrain/terrain_options.h"

namespace sirvio::sim {

class TerrainRenderer;

// The "sim.noise" section: which noise sources are on, and the image noise level.
struct NoiseOptions {
  bool imu = true;
  bool lrf = true;
  bool pixels = true;         // feature-level mode's pixel noise (σ = camera.pixel_noise_sigma)
  double image_sigma = 1.0;   // additive grey-level noise on rendered images (0: none)
  Eigen::Vector3d initial_gyro_bias = Eigen::Vector3d::Zero();   // rad/s
  Eigen::Vector3d initial_accel_bias = Eigen::Vector3d::Zero();  // m/s²

  template <class V>
  void visit(V& v) {
    v.field("imu", imu, "IMU white noise and bias walks");
    v.field("lrf", lrf, "LRF range noise (sigma from sensors.lrf)");
    v.field("pixels", pixels, "feature-mode pixel noise (sigma from sensors.camera)");
    v.field("image_sigma", image_sigma, "grey levels, additive Gaussian on images",
            Check::nonNegative());
    v.field("initial_gyro_bias", initial_gyro_bias, "rad/s");
    v.field("initial_accel_bias", initial_accel_bias, "m/s^2");
  }
};

// The "sim" section of a config file.
struct SimOptions {
  std::string mode = "images";  // images: render frames; features: FrameTracks, no images
  double duration = 0.0;        // s of the trajectory to simulate; 0: all of it
  TerrainOptions terrain;
  RenderOptions render;
  TrajectoryOptions trajectory;
  NoiseOptions noise;
  FeatureTrackOptions features;

  template <class V>
  void visit(V& v) {
    v.field("mode", mode, "images | features", Check::oneOf({"images", "features"}));
    v.field("duration", duration, "s to simulate, 0: the whole trajectory",
            Check::nonNegative());
    v.section("terrain", terrain);
    v.section("render", render);
    v.section("trajectory", trajectory);
    v.section("noise", noise);
    v.section("features", features);
  }
};

// One measurement of the stream.
struct SimEvent {
  enum class Kind { kImu, kRange, kImage, kTracks };
  Kind kind = Kind::kImu;
  ImuSample imu;        // kImu
  NavState truth;       // kImu: the ground truth at imu.t, biases included
  RangeSample range;    // kRange
  ImageFrame image;     // kImage (images mode)
  FrameTracks tracks;   // kTracks (features mode)
  uint64_t frame_index = 0;  // kImage, kTracks
};

// The simulator as an in-memory, time-ordered stream: IMU samples (each with its ground
// truth), LRF ranges, and either rendered images or FrameTracks, generated on demand so that
// a Monte Carlo run never holds a sequence in memory nor writes it to disk. Events come in
// time order; at one time the IMU comes first, then the range, then the image or tracks.
// Times are whole nanoseconds converted by core/time.h, so that the streams' clocks line up
// exactly with the dataset written from them.
class SimulationStream {
 public:
  // Builds the terrain from options.terrain.
  SimulationStream(const SimOptions& options, const SensorOptions& sensors, uint64_t seed);
  // Uses the given terrain (tests, or Monte Carlo runs sharing one terrain).
  SimulationStream(const SimOptions& options, const SensorOptions& sensors, uint64_t seed,
                   std::shared_ptr<const Terrain> terrain);
  ~SimulationStream();

  // The next event; false once the duration is exhausted.
  bool next(SimEvent* event);

  const SimOptions& options() const { return options_; }
  const SensorOptions& sensors() const { return sensors_; }
  std::shared_ptr<const Terrain> terrain() const { return terrain_; }
  const TrajectorySample& trajectorySample() const { return trajectory_; }
  const ConstantVelocityTrajectory& trajectory() const { return trajectory_.trajectory; }
  const PinholeCamera& camera() const { return camera_; }
  bool featureMode() const { return features_ != nullptr; }
  // The feature-level simulator (features mode; null otherwise), for its tracks' true points.
  const FeatureTrackSimulator* featureSimulator() const { return features_.get(); }

  double duration() const { return duration_; }
  size_t imuCount() const { return imu_count_; }
  size_t frameCount() const { return frame_count_; }
  // Fraction of the events already delivered, for progress reports.
  double progress() const;
  // CPU seconds of the calling threads spent rendering the images so far (and adding their
  // noise): the render share of a run (core/cpu_clock.h; sim.render.threads = 1 counts all).
  double renderCpuSeconds() const { return render_cpu_s_; }

  // Ground-truth pose and velocity at any t (biases are only known at IMU samples).
  NavState groundTruth(double t) const { return trajectory_.trajectory.state(t); }
  Eigen::Isometry3d T_WC(double t) const;

 private:
  void init(uint64_t seed);
  static int64_t tickNs(uint64_t k, double rate_hz);

  SimOptions options_;
  SensorOptions sensors_;
  std::shared_ptr<const Terrain> terrain_;
  TrajectorySample trajectory_;
  PinholeCamera camera_;
  double duration_ = 0.0;
  int64_t end_ns_ = 0;

  std::unique_ptr<ImuModel> imu_;
  std::unique_ptr<LrfModel> lrf_;
  std::unique_ptr<TerrainRenderer> renderer_;
  std::unique_ptr<ImageNoise> image_noise_;
  std::unique_ptr<FeatureTrackSimulator> features_;

  uint64_t imu_k_ = 0, lrf_k_ = 0, frame_k_ = 0;
  size_t imu_count_ = 0, lrf_count_ = 0, frame_count_ = 0;
  std::optional<RangeSample> last_range_;  // the LRF reading made at last_range_ns_
  int64_t last_range_ns_ = -1;
  double render_cpu_s_ = 0.0;
};

}  // namespace sirvio::sim

#include "sim/simulation.h"

#include <cmath>
#include <limits>
#include <utility>

#include "core/cpu_clock.h"
#include "core/error.h"
#include "sim/render/terrain_renderer.h"
#include "sim/terrain/terrain_factory.h"

namespace sirvio::sim {

SimulationStream::SimulationStream(const SimOptions& options, const SensorOptions& sensors,
                                   uint64_t seed)
    : SimulationStream(options, sensors, seed, makeTerrain(options.terrain)) {}

SimulationStream::SimulationStream(const SimOptions& options, const SensorOptions& sensors,
                                   uint64_t seed, std::shared_ptr<const Terrain> terrain)
    : options_(options),
      sensors_(sensors),
      terrain_(std::move(terrain)),
      camera_(sensors.camera.camera()) {
  if (!terrain_) throw Error("sim: no terrain");
  init(seed);
}

SimulationStream::~SimulationStream() = default;

int64_t SimulationStream::tickNs(uint64_t k, double rate_hz) {
  return std::llround(static_cast<double>(k) * 1e9 / rate_hz);
}

void SimulationStream::init(uint64_t seed) {
  sensors_.validate("sensors");
  trajectory_ = makeTrajectory(options_.trajectory, *terrain_, sensors_,
                               deriveSeed(seed, "trajectory"));
  duration_ = trajectory_.trajectory.duration();
  if (options_.duration > 0.0) duration_ = std::min(duration_, options_.duration);
  end_ns_ = toNanoseconds(duration_);

  const auto count = [&](double rate) {
    uint64_t n = static_cast<uint64_t>(std::floor(duration_ * rate + 1e-9)) + 1;
    while (n > 0 && tickNs(n - 1, rate) > end_ns_) --n;
    return static_cast<size_t>(n);
  };
  imu_count_ = count(sensors_.imu.rate_hz);
  lrf_count_ = count(sensors_.lrfRateHz());
  frame_count_ = count(sensors_.camera.rate_hz);

  const NoiseOptions& n = options_.noise;
  imu_ = std::make_unique<ImuModel>(sensors_.imu, sensors_.gravity_W, deriveSeed(seed, "imu"),
                                    n.imu, n.initial_gyro_bias, n.initial_accel_bias);
  lrf_ = std::make_unique<LrfModel>(sensors_.lrf, sensors_.camera.T_IC, terrain_,
                                    deriveSeed(seed, "lrf"), n.lrf);
  if (options_.mode == "features") {
    features_ = std::make_unique<FeatureTrackSimulator>(
        terrain_, sensors_, options_.features, deriveSeed(seed, "features"), n.pixels);
  } else if (options_.mode == "images") {
    renderer_ = std::make_unique<TerrainRenderer>(terrain_, options_.render);
    image_noise_ = std::make_unique<ImageNoise>(n.image_sigma, deriveSeed(seed, "image"));
  } else {
    throw Error("sim.mode: unknown mode '" + options_.mode + "' (images or features)");
  }
}

double SimulationStream::progress() const {
  const double total = static_cast<double>(imu_count_ + frame_count_);
  return total > 0.0 ? static_cast<double>(imu_k_ + frame_k_) / total : 1.0;
}

Eigen::Isometry3d SimulationStream::T_WC(double t) const {
  return trajectory_.trajectory.T_WI(t) * sensors_.camera.T_IC;
}

bool SimulationStream::next(SimEvent* event) {
  constexpr int64_t kNone = std::numeric_limits<int64_t>::max();
  const ConstantVelocityTrajectory& traj = trajectory_.trajectory;
  for (;;) {
    const int64_t imu_ns = imu_k_ < imu_count_ ? tickNs(imu_k_, sensors_.imu.rate_hz) : kNone;
    const int64_t lrf_ns = lrf_k_ < lrf_count_ ? tickNs(lrf_k_, sensors_.lrfRateHz()) : kNone;
    const int64_t cam_ns =
        frame_k_ < frame_count_ ? tickNs(frame_k_, sensors_.camera.rate_hz) : kNone;
    const int64_t now = std::min({imu_ns, lrf_ns, cam_ns});
    if (now == kNone) return false;
    const double t = toSeconds(now);

    if (imu_ns == now) {
      ++imu_k_;
      event->kind = SimEvent::Kind::kImu;
      event->imu = imu_->measure(t, traj.orientation(), traj.acceleration(), traj.angularVelocity());
      event->truth = traj.state(t);
      event->truth.b_g = imu_->gyroBias();
      event->truth.b_a = imu_->accelBias();
      return true;
    }
    if (lrf_ns == now) {
      ++lrf_k_;
      last_range_ = lrf_->measure(t, traj.T_WI(t));
      last_range_ns_ = now;
      if (!last_range_) continue;  // out of range: no reading at all
      event->kind = SimEvent::Kind::kRange;
      event->range = *last_range_;
      return true;
    }
    event->frame_index = frame_k_++;
    if (features_) {
      const std::optional<RangeSample> range =
          last_range_ns_ == now ? last_range_ : std::optional<RangeSample>();
      event->kind = SimEvent::Kind::kTracks;
      event->tracks = features_->step(t, traj.T_WI(t), range);
    } else {
      event->kind = SimEvent::Kind::kImage;
      event->image.t = t;
      const double cpu0 = threadCpuSeconds();
      event->image.image = renderer_->render(camera_, T_WC(t));
      image_noise_->apply(event->image.image, event->frame_index);
      render_cpu_s_ += threadCpuSeconds() - cpu0;
    }
    return true;
  }
}

}  // namespace sirvio::sim

#include "sim/dataset_generator.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/dataset.h"
#include "core/error.h"
#include "core/tracks_io.h"

namespace sirvio::sim {

std::string simulationConfigText(const SimulationStream& stream, uint64_t seed) {
  const TrajectorySample& s = stream.trajectorySample();
  const ConstantVelocityTrajectory& traj = s.trajectory;
  std::ostringstream out;
  out << std::setprecision(17);
  out << "# Written by sirvio_sim; reproduce with --seed " << seed
      << " and this file as --config.\n"
      << "# trajectory: p0_WI = [" << traj.position(0.0).transpose() << "], v_WI = ["
      << traj.velocity().transpose() << "], duration " << traj.duration() << " s, "
      << s.attempts << " sampling attempt(s); simulated " << stream.duration() << " s\n";
  out << printConfig("sensors", stream.sensors()) << printConfig("sim", stream.options());
  return out.str();
}

GenerateSummary generateDataset(SimulationStream& stream, uint64_t seed,
                                const std::string& out_dir, bool overwrite,
                                const std::function<void(const GenerateProgress&)>& progress) {
  namespace fs = std::filesystem;
  if (fs::exists(out_dir) && !overwrite)
    throw Error(out_dir, 0, "output folder exists; pass --overwrite to replace it");
  const auto start = std::chrono::steady_clock::now();
  GenerateSummary summary;
  summary.sim_seconds = stream.duration();

  DatasetWriter writer(out_dir, stream.sensors(), overwrite);
  std::unique_ptr<FrameTracksWriter> tracks;
  if (stream.featureMode()) {
    const fs::path path = fs::path(out_dir) / kTracksPath;
    fs::create_directories(path.parent_path());
    tracks = std::make_unique<FrameTracksWriter>(path.string(), overwrite);
  }

  SimEvent e;
  while (stream.next(&e)) {
    switch (e.kind) {
      case SimEvent::Kind::kImu:
        writer.addImu(e.imu);
        writer.addGroundTruth(e.truth);
        ++summary.imu;
        continue;
      case SimEvent::Kind::kRange:
        writer.addRange(e.range);
        ++summary.ranges;
        continue;
      case SimEvent::Kind::kImage:
        writer.addImage(e.image);
        break;
      case SimEvent::Kind::kTracks:
        tracks->write(e.tracks);
        summary.observations += e.tracks.obs.size();
        for (const Observation& o : e.tracks.obs)
          if (o.is_range_feature && o.track_length == 1) ++summary.range_features;
        break;
    }
    ++summary.frames;
    if (progress) {
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      GenerateProgress p;
      p.fraction = stream.progress();
      p.frames = summary.frames;
      p.total_frames = stream.frameCount();
      p.frames_per_second = wall > 0.0 ? summary.frames / wall : 0.0;
      progress(p);
    }
  }
  if (tracks) tracks->close();
  writer.close();

  const fs::path config = fs::path(out_dir) / "sim.yaml";
  std::ofstream file(config);
  file << simulationConfigText(stream, seed);
  if (!file) throw Error(config.string(), 0, "cannot write the simulation config");

  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace sirvio::sim

#include "sim/simulation_source.h"

#include <utility>

namespace sirvio::sim {

bool SimulationSource::next(MeasurementEvent* event) {
  SimEvent e;
  if (!stream_.next(&e)) return false;
  event->truth.reset();
  switch (e.kind) {
    case SimEvent::Kind::kImu:
      event->kind = MeasurementEvent::Kind::kImu;
      event->imu = e.imu;
      event->truth = e.truth;
      break;
    case SimEvent::Kind::kRange:
      event->kind = MeasurementEvent::Kind::kRange;
      event->range = e.range;
      break;
    case SimEvent::Kind::kImage:
      event->kind = MeasurementEvent::Kind::kImage;
      event->image = std::move(e.image);
      break;
    case SimEvent::Kind::kTracks:
      event->kind = MeasurementEvent::Kind::kTracks;
      event->tracks = std::move(e.tracks);
      break;
  }
  return true;
}

}  // namespace sirvio::sim

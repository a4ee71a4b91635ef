#include "core/sensor_options.h"

#include <cmath>

namespace sirvio {

PinholeCamera CameraOptions::camera() const {
  const RadTanDistortion d{distortion[0], distortion[1], distortion[2], distortion[3]};
  if (fx == 0.0) {
    const PinholeCamera fov =
        PinholeCamera::fromHorizontalFov(width, height, horizontal_fov_deg * M_PI / 180.0);
    return PinholeCamera(width, height, fov.fx(), fov.fy(), fov.cx(), fov.cy(), d);
  }
  return PinholeCamera(width, height, fx, fy == 0.0 ? fx : fy, cx == 0.0 ? 0.5 * width : cx,
                       cy == 0.0 ? 0.5 * height : cy, d);
}

void SensorOptions::validate(const std::string& source) const {
  if (!(lrf.min_range < lrf.max_range))
    throw Error(source, 0, "sensors.lrf.min_range must be below sensors.lrf.max_range");
  if (!gravity_W.allFinite()) throw Error(source, 0, "sensors.gravity_W must be finite");
}

}  // namespace sirvio

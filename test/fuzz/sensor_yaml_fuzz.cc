// readCameraYaml / readImuYaml / readLrfYaml (core/sensor_yaml.h); SIRVIO_FUZZ_HARNESS
// picks the sensor. The bytes are SENSOR/sensor.yaml. Invariants of what a reader returns:
// every option it set passes the checks of the config's "sensors" section (the fields a
// file does not give keep the defaults, which pass), the camera still builds a
// PinholeCamera, min_range < max_range, gravity finite, T_BS rigid. The options are then
// printed and read back through the config loader, which must accept them unchanged.
#include <cmath>

#include "core/config.h"
#include "core/pinhole_camera.h"
#include "core/sensor_options.h"
#include "core/sensor_yaml.h"
#include "test/fuzz/fuzz_support.h"

using namespace sirvio;

namespace {

const std::string kHarness = SIRVIO_FUZZ_HARNESS;

// The reader's result must be a valid "sensors" section: print it, read it back, compare.
void checkReadsBack(const SensorOptions& sensors) {
  const std::string printed = printConfig("sensors", sensors);
  SensorOptions back;
  const bool ok = fuzz::readsOrRejects([&] {
    ConfigFile::fromString(printed).read("sensors", back);
    back.validate("<printed>");
  });
  FUZZ_EXPECT(ok, "the sensors read from sensor.yaml fail the config's checks:\n" + printed);
  FUZZ_EXPECT(printConfig("sensors", back) == printed, "sensors do not read back unchanged");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string sensor = kHarness == "sensor_yaml_camera" ? "cam0"
                             : kHarness == "sensor_yaml_imu"  ? "imu0"
                                                              : "lrf0";
  const std::string path = fuzz::scratchDir() + "/" + sensor + "/sensor.yaml";
  fuzz::writeFile(path, data, size);
  SensorOptions sensors;
  std::optional<Eigen::Isometry3d> T_BS;
  const bool ok = fuzz::readsOrRejects(
      [&] {
        if (sensor == "cam0")
          T_BS = readCameraYaml(path, &sensors.camera);
        else if (sensor == "imu0")
          T_BS = readImuYaml(path, &sensors.imu, &sensors.gravity_W);
        else
          T_BS = readLrfYaml(path, &sensors.lrf);
      },
      path);
  if (!ok) return 0;
  if (T_BS) FUZZ_EXPECT(fuzz::isRigid(*T_BS), "T_BS is not a rigid transform");
  if (sensor == "cam0") {
    const bool builds = fuzz::readsOrRejects([&] { sensors.camera.camera(); });
    FUZZ_EXPECT(builds, "the camera read from sensor.yaml does not build a PinholeCamera");
    const PinholeCamera cam = sensors.camera.camera();
    FUZZ_EXPECT(std::isfinite(cam.fx()) && std::isfinite(cam.fy()) && cam.fx() > 0.0 &&
                    cam.fy() > 0.0 && std::isfinite(cam.cx()) && std::isfinite(cam.cy()),
                "camera intrinsics not positive and finite");
  }
  if (sensor == "lrf0")
    FUZZ_EXPECT(sensors.lrf.min_range < sensors.lrf.max_range, "min_range >= max_range");
  FUZZ_EXPECT(sensors.gravity_W.allFinite(), "gravity not finite");
  checkReadsBack(sensors);
  return 0;
}

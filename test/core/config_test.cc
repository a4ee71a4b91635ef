#include "core/config.h"

#include <gtest/gtest.h>

#include <random>

#include "core/sensor_options.h"
#include "core/so3.h"
#include "test/core/test_files.h"

namespace sirvio {
namespace {

using test::TempDir;

const std::string kConfigDir = std::string(SIRVIO_SOURCE_DIR) + "/config/";

SensorOptions loadSensors(const std::string& path) {
  SensorOptions s;
  const ConfigFile file = ConfigFile::load(path);
  file.read("sensors", s);
  s.validate(path);
  return s;
}

TEST(Config, ShippedMahdMatchesThePaper) {
  const SensorOptions s = loadSensors(kConfigDir + "mahd.yaml");
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_EQ(s.camera.height, 480);
  EXPECT_EQ(s.camera.horizontal_fov_deg, 90.0);
  const PinholeCamera cam = s.camera.camera();
  EXPECT_NEAR(cam.fx(), 320.0, 1e-12);
  EXPECT_NEAR(cam.fy(), 320.0, 1e-12);
  EXPECT_EQ(cam.cx(), 320.0);
  EXPECT_EQ(cam.cy(), 240.0);
  EXPECT_TRUE(cam.distortion().isZero());
  EXPECT_EQ(s.camera.pixel_noise_sigma, 1.0);
  EXPECT_TRUE(s.camera.T_IC.matrix().isIdentity(0.0));
  EXPECT_EQ(s.imu.rate_hz, 200.0);
  EXPECT_EQ(s.imu.gyro_noise_density, 0.0013);
  EXPECT_EQ(s.imu.gyro_random_walk, 0.00013);
  EXPECT_EQ(s.imu.accel_noise_density, 0.0083);
  EXPECT_EQ(s.imu.accel_random_walk, 0.00083);
  EXPECT_EQ(s.lrf.sigma, 1.0);
  EXPECT_EQ(s.lrf.min_range, 10.0);
  EXPECT_EQ(s.lrf.max_range, 14000.0);
  EXPECT_TRUE(s.lrf.T_CL.matrix().isIdentity(0.0));
  EXPECT_EQ(s.gravity_W, Eigen::Vector3d(0, 0, -3.721));
}

TEST(Config, ShippedMahdEqualsTheCompiledDefaults) {
  const SensorOptions s = loadSensors(kConfigDir + "mahd.yaml");
  EXPECT_EQ(printConfig("sensors", s), printConfig("sensors", SensorOptions{}));
}

TEST(Config, ShippedEurocMatchesTheVISensor) {
  const SensorOptions s = loadSensors(kConfigDir + "euroc.yaml");
  EXPECT_EQ(s.camera.width, 752);
  EXPECT_EQ(s.camera.height, 480);
  const PinholeCamera cam = s.camera.camera();
  EXPECT_EQ(cam.fx(), 458.654);
  EXPECT_EQ(cam.fy(), 457.296);
  EXPECT_EQ(cam.cx(), 367.215);
  EXPECT_EQ(cam.cy(), 248.375);
  EXPECT_EQ(cam.distortion().k1, -0.28340811);
  EXPECT_EQ(cam.distortion().k2, 0.07395907);
  EXPECT_EQ(cam.distortion().p1, 0.00019359);
  EXPECT_EQ(cam.distortion().p2, 1.76187114e-05);
  EXPECT_EQ(s.camera.rate_hz, 20.0);
  EXPECT_EQ(s.camera.T_IC(0, 0), 0.0148655429818);
  EXPECT_EQ(s.camera.T_IC(1, 3), -0.064676986768);
  EXPECT_EQ(s.camera.T_IC(2, 2), 0.999660727178);
  EXPECT_EQ(s.imu.gyro_noise_density, 1.6968e-04);
  EXPECT_EQ(s.imu.gyro_random_walk, 1.9393e-05);
  EXPECT_EQ(s.imu.accel_noise_density, 2.0e-3);
  EXPECT_EQ(s.imu.accel_random_walk, 3.0e-3);
  EXPECT_EQ(s.gravity_W, Eigen::Vector3d(0, 0, -9.81));
}

TEST(Config, PrintReadRoundTripIsExact) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.01, 10.0);
  std::normal_distribution<double> n(0.0, 1.0);
  SensorOptions s;
  s.camera.width = 1024;
  s.camera.height = 768;
  s.camera.horizontal_fov_deg = u(rng) * 10;
  s.camera.fx = u(rng) * 100;
  s.camera.fy = u(rng) * 100;
  s.camera.cx = u(rng) * 50;
  s.camera.cy = u(rng) * 50;
  s.camera.distortion = Eigen::Vector4d(n(rng), n(rng), n(rng), n(rng)) * 1e-3;
  s.camera.rate_hz = u(rng);
  s.camera.pixel_noise_sigma = u(rng);
  s.camera.T_IC.linear() = so3::Exp(Eigen::Vector3d(n(rng), n(rng), n(rng)));
  s.camera.T_IC.translation() = Eigen::Vector3d(n(rng), n(rng), n(rng));
  s.imu.rate_hz = u(rng) * 100;
  s.imu.gyro_noise_density = u(rng) * 1e-4;
  s.imu.gyro_random_walk = u(rng) * 1e-5;
  s.imu.accel_noise_density = u(rng) * 1e-3;
  s.imu.accel_random_walk = u(rng) * 1e-4;
  s.lrf.sigma = u(rng);
  s.lrf.min_range = u(rng);
  s.lrf.max_range = 1000 + u(rng);
  s.lrf.rate_hz = u(rng);
  s.lrf.T_CL.linear() = so3::Exp(Eigen::Vector3d(n(rng), n(rng), n(rng)));
  s.lrf.T_CL.translation() = Eigen::Vector3d(n(rng), n(rng), n(rng));
  s.gravity_W = Eigen::Vector3d(n(rng), n(rng), n(rng));

  const std::string text = printConfig("sensors", s);
  SensorOptions back;
  ConfigFile::fromString(text).read("sensors", back);
  EXPECT_EQ(printConfig("sensors", back), text);
  EXPECT_EQ(back.camera.width, s.camera.width);
  EXPECT_EQ(back.camera.height, s.camera.height);
  EXPECT_EQ(back.camera.horizontal_fov_deg, s.camera.horizontal_fov_deg);
  EXPECT_EQ(back.camera.fx, s.camera.fx);
  EXPECT_EQ(back.camera.fy, s.camera.fy);
  EXPECT_EQ(back.camera.cx, s.camera.cx);
  EXPECT_EQ(back.camera.cy, s.camera.cy);
  EXPECT_EQ(back.camera.distortion, s.camera.distortion);
  EXPECT_EQ(back.camera.rate_hz, s.camera.rate_hz);
  EXPECT_EQ(back.camera.pixel_noise_sigma, s.camera.pixel_noise_sigma);
  EXPECT_EQ(back.camera.T_IC.matrix(), s.camera.T_IC.matrix());
  EXPECT_EQ(back.imu.rate_hz, s.imu.rate_hz);
  EXPECT_EQ(back.imu.gyro_noise_density, s.imu.gyro_noise_density);
  EXPECT_EQ(back.imu.gyro_random_walk, s.imu.gyro_random_walk);
  EXPECT_EQ(back.imu.accel_noise_density, s.imu.accel_noise_density);
  EXPECT_EQ(back.imu.accel_random_walk, s.imu.accel_random_walk);
  EXPECT_EQ(back.lrf.sigma, s.lrf.sigma);
  EXPECT_EQ(back.lrf.min_range, s.lrf.min_range);
  EXPECT_EQ(back.lrf.max_range, s.lrf.max_range);
  EXPECT_EQ(back.lrf.rate_hz, s.lrf.rate_hz);
  EXPECT_EQ(back.lrf.T_CL.matrix(), s.lrf.T_CL.matrix());
  EXPECT_EQ(back.gravity_W, s.gravity_W);
}

TEST(Config, MissingKeysKeepDefaults) {
  SensorOptions s;
  ConfigFile::fromString("sensors:\n  imu:\n    rate_hz: 400\n").read("sensors", s);
  EXPECT_EQ(s.imu.rate_hz, 400.0);
  EXPECT_EQ(s.imu.gyro_noise_density, 0.0013);
  EXPECT_EQ(s.camera.width, 640);
}

// Writes `yaml` to a file and expects loading its sensors section to fail with `needles`.
void expectConfigError(const TempDir& dir, const std::string& yaml,
                       const std::vector<std::string>& needles) {
  const std::string path = dir / "bad.yaml";
  test::writeFile(path, yaml);
  EXPECT_TRUE(test::throwsError([&] { loadSensors(path); }, needles));
}

TEST(Config, UnknownKeyIsNamed) {
  TempDir dir;
  expectConfigError(dir, "sensors:\n  camera:\n    width: 640\n    widht: 640\n",
                    {"bad.yaml:4", "unknown key 'sensors.camera.widht'", "width"});
}

TEST(Config, MistypedValueIsNamed) {
  TempDir dir;
  expectConfigError(dir, "sensors:\n  imu:\n    rate_hz: abc\n",
                    {"bad.yaml:3", "sensors.imu.rate_hz", "expected a number", "'abc'"});
  expectConfigError(dir, "sensors:\n  camera:\n    width: 640.5\n",
                    {"bad.yaml:3", "sensors.camera.width", "integer"});
  expectConfigError(dir, "sensors:\n  gravity_W: [0, 0]\n",
                    {"bad.yaml:2", "sensors.gravity_W", "expected 3 numbers, got 2"});
  expectConfigError(dir, "sensors:\n  imu: 5\n", {"bad.yaml:2", "sensors.imu", "map"});
}

TEST(Config, NegativeNoiseDensityIsRejected) {
  TempDir dir;
  expectConfigError(dir, "sensors:\n  imu:\n    rate_hz: 200\n    gyro_noise_density: -0.0013\n",
                    {"bad.yaml:4", "sensors.imu.gyro_noise_density", "must be >= 0", "-0.0013"});
  expectConfigError(dir, "sensors:\n  lrf:\n    sigma: 0\n",
                    {"bad.yaml:3", "sensors.lrf.sigma", "must be > 0"});
}

TEST(Config, UnknownSectionIsNamed) {
  TempDir dir;
  expectConfigError(dir, "# comment\nsensor:\n  imu:\n    rate_hz: 200\n",
                    {"bad.yaml:2", "unknown section 'sensor'", "sensors"});
}

TEST(Config, DuplicateKeyIsRejected) {
  TempDir dir;
  expectConfigError(dir, "sensors:\n  imu:\n    rate_hz: 200\n    rate_hz: 400\n",
                    {"bad.yaml:4", "duplicate key 'sensors.imu.rate_hz'"});
  expectConfigError(dir, "sensors:\n  imu: {}\nsensors:\n  lrf: {}\n",
                    {"bad.yaml:3", "duplicate section 'sensors'"});
}

TEST(Config, NonRigidTransformIsRejected) {
  TempDir dir;
  expectConfigError(dir,
                    "sensors:\n  camera:\n    T_IC: [2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n",
                    {"bad.yaml:3", "sensors.camera.T_IC", "not a rotation"});
}

TEST(Config, CrossFieldValidation) {
  TempDir dir;
  expectConfigError(dir, "sensors:\n  lrf:\n    min_range: 100\n    max_range: 50\n",
                    {"bad.yaml", "min_range must be below", "max_range"});
}

TEST(Config, MissingFileAndSyntaxError) {
  TempDir dir;
  EXPECT_SIRVIO_ERROR(ConfigFile::load(dir / "none.yaml"), "none.yaml", "not found");
  expectConfigError(dir, "sensors:\n  imu: [1, 2\n", {"bad.yaml:", "YAML syntax error"});
}

// Found by fuzzing (docs/reliability.md): yaml-cpp lets a key be a list or a map; that is a
// sirvio::Error naming the line, not yaml-cpp's bad-conversion exception.
TEST(Config, KeyThatIsNotANameIsAnError) {
  EXPECT_SIRVIO_ERROR(ConfigFile::fromString("? [a, b]\n: 1\n", "c.yaml"), "c.yaml:1",
                      "a key must be a plain name");
  const ConfigFile f = ConfigFile::fromString("sensors:\n  ? {a: 1}\n  : 2\n", "c.yaml");
  SensorOptions o;
  EXPECT_SIRVIO_ERROR(f.read("sensors", o), "c.yaml:2", "sensors: a key must be a plain name");
}

// --set overrides a key of the file (or adds one) and is checked exactly like the file.
TEST(Config, SetOverridesAndAddsKeys) {
  ConfigFile file = ConfigFile::fromString("sensors:\n  imu:\n    rate_hz: 400\n", "a.yaml");
  file.set("sensors.imu.rate_hz=250");
  file.set("sensors.lrf.sigma=0.5");
  file.set("sensors.gravity_W=[0, 0, -3.7]");
  SensorOptions s;
  file.read("sensors", s);
  EXPECT_EQ(s.imu.rate_hz, 250.0);
  EXPECT_EQ(s.lrf.sigma, 0.5);
  EXPECT_EQ(s.gravity_W, Eigen::Vector3d(0, 0, -3.7));
  EXPECT_EQ(s.camera.rate_hz, SensorOptions().camera.rate_hz);  // untouched keys keep theirs

  ConfigFile empty = ConfigFile::fromString("", "none");
  empty.set("sensors.camera.width=320");
  SensorOptions t;
  empty.read("sensors", t);
  EXPECT_EQ(t.camera.width, 320);
}

TEST(Config, SetRejectsLikeTheFile) {
  const auto reads = [](const std::string& assignment) {
    ConfigFile file = ConfigFile::fromString("sensors:\n  imu:\n    rate_hz: 400\n", "a.yaml");
    file.set(assignment);
    SensorOptions s;
    file.read("sensors", s);
  };
  EXPECT_TRUE(test::throwsError([&] { reads("sensors.imu.rate_hz=abc"); },
                                {"--set sensors.imu.rate_hz=abc", "expected a number"}));
  EXPECT_TRUE(test::throwsError([&] { reads("sensors.lrf.sigma=0"); },
                                {"--set sensors.lrf.sigma=0", "must be > 0"}));
  EXPECT_TRUE(test::throwsError([&] { reads("sensors.camera.widht=3"); },
                                {"--set sensors.camera.widht=3", "unknown key", "width"}));
  EXPECT_TRUE(test::throwsError([&] { reads("sensors.gravity_W=[1, 2]"); },
                                {"--set sensors.gravity_W", "expected 3 numbers, got 2"}));
  ConfigFile file = ConfigFile::fromString("sensors:\n  imu:\n    rate_hz: 400\n", "a.yaml");
  EXPECT_TRUE(test::throwsError([&] { file.set("sensors.imu.rate_hz"); }, {"section.key=value"}));
  EXPECT_TRUE(test::throwsError([&] { file.set("sensor.imu.rate_hz=3"); },
                                {"unknown section 'sensor'", "sensors"}));
  EXPECT_TRUE(test::throwsError([&] { file.set("sensors=3"); }, {"no key"}));
  EXPECT_TRUE(test::throwsError([&] { file.set("sensors.imu.rate_hz.x=3"); },
                                {"'rate_hz' is not a map"}));
  EXPECT_TRUE(test::throwsError([&] { file.set("sensors..x=3"); }, {"empty key"}));
  // The file's own errors still name the file and line.
  ConfigFile bad = ConfigFile::fromString("sensors:\n  imu:\n    rate_hz: -1\n", "b.yaml");
  bad.set("sensors.lrf.sigma=0.5");
  EXPECT_TRUE(test::throwsError(
      [&] {
        SensorOptions s;
        bad.read("sensors", s);
      },
      {"b.yaml:3", "sensors.imu.rate_hz"}));
}

}  // namespace
}  // namespace sirvio

#include "core/sensor_yaml.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/csv.h"
#include "core/error.h"

namespace sirvio {
namespace {

constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

// EuRoC's matrix block {cols, rows, data}.
struct MatrixYaml {
  int cols = 4, rows = 4;
  std::vector<double> data;

  template <class V>
  void visit(V& v) {
    v.field("cols", cols, "", Check::between(4, 4));
    v.field("rows", rows, "", Check::between(4, 4));
    v.field("data", data, "row-major");
  }
};

struct CameraYaml {
  std::string sensor_type = "camera", comment, camera_model = "pinhole",
              distortion_model = "radial-tangential";
  MatrixYaml T_BS;
  double rate_hz = kUnset, pixel_noise_sigma = kUnset;
  std::vector<double> resolution, intrinsics, distortion_coefficients;

  template <class V>
  void visit(V& v) {
    v.field("sensor_type", sensor_type, "", Check::oneOf({"camera"}));
    v.field("comment", comment, "");
    v.section("T_BS", T_BS);
    v.field("rate_hz", rate_hz, "", Check::positive());
    v.field("resolution", resolution, "width height", Check::atLeast(16));
    v.field("camera_model", camera_model, "", Check::oneOf({"pinhole"}));
    v.field("intrinsics", intrinsics, "fu fv cu cv", Check::positive());
    // Kalibr spells EuRoC's model "radtan".
    v.field("distortion_model", distortion_model, "",
            Check::oneOf({"radial-tangential", "radtan"}));
    v.field("distortion_coefficients", distortion_coefficients, "k1 k2 p1 p2");
    v.field("pixel_noise_sigma", pixel_noise_sigma, "", Check::positive());
  }
};

struct ImuYaml {
  std::string sensor_type = "imu", comment;
  MatrixYaml T_BS;
  double rate_hz = kUnset, gyroscope_noise_density = kUnset, gyroscope_random_walk = kUnset,
         accelerometer_noise_density = kUnset, accelerometer_random_walk = kUnset;
  std::vector<double> gravity_W;

  template <class V>
  void visit(V& v) {
    v.field("sensor_type", sensor_type, "", Check::oneOf({"imu"}));
    v.field("comment", comment, "");
    v.section("T_BS", T_BS);
    v.field("rate_hz", rate_hz, "", Check::positive());
    v.field("gyroscope_noise_density", gyroscope_noise_density, "", Check::nonNegative());
    v.field("gyroscope_random_walk", gyroscope_random_walk, "", Check::nonNegative());
    v.field("accelerometer_noise_density", accelerometer_noise_density, "", Check::nonNegative());
    v.field("accelerometer_random_walk", accelerometer_random_walk, "", Check::nonNegative());
    v.field("gravity_W", gravity_W, "");
  }
};

struct LrfYaml {
  std::string sensor_type = "lrf", comment;
  MatrixYaml T_BS;
  double rate_hz = kUnset, sigma = kUnset, min_range = kUnset, max_range = kUnset;

  template <class V>
  void visit(V& v) {
    v.field("sensor_type", sensor_type, "", Check::oneOf({"lrf"}));
    v.field("comment", comment, "");
    v.section("T_BS", T_BS);
    v.field("rate_hz", rate_hz, "", Check::positive());
    v.field("sigma", sigma, "", Check::positive());
    v.field("min_range", min_range, "", Check::nonNegative());
    v.field("max_range", max_range, "", Check::positive());
  }
};

// A parsed sensor.yaml and the helpers to report a problem at one of its keys.
class YamlFile {
 public:
  YamlFile(const std::string& path, const std::string& sensor) : path_(path), sensor_(sensor) {
    if (!std::filesystem::is_regular_file(path)) throw Error(path, 0, "sensor.yaml not found");
    try {
      root_ = YAML::LoadFile(path);
    } catch (const YAML::ParserException& e) {
      throw Error(path, e.mark.line + 1, "YAML syntax error: " + e.msg);
    } catch (const YAML::BadFile&) {
      throw Error(path, 0, "cannot read sensor.yaml");
    }
    if (!root_ || root_.IsNull()) root_ = YAML::Node(YAML::NodeType::Map);
    if (!root_.IsMap()) throw Error(path, root_.Mark().line + 1, "expected a map of settings");
  }

  template <class Options>
  void read(Options& options) const {
    ConfigReader reader(root_, path_, sensor_);
    options.visit(reader);
    reader.rejectUnknownKeys();
  }

  [[noreturn]] void fail(const char* key, const std::string& reason) const {
    const YAML::Node n = root_[key];
    throw Error(path_, n ? n.Mark().line + 1 : 0, sensor_ + "." + key + ": " + reason);
  }

  void expectSize(const char* key, const std::vector<double>& list, size_t n) const {
    if (list.size() != n)
      fail(key, "expected " + std::to_string(n) + " numbers, got " + std::to_string(list.size()));
  }

  std::optional<Eigen::Isometry3d> transform(const MatrixYaml& m) const {
    if (!root_["T_BS"]) return std::nullopt;
    if (!root_["T_BS"]["data"]) fail("T_BS", "missing 'data' (16 numbers, row-major)");
    const YAML::Node data = root_["T_BS"]["data"];
    auto bad = [&](const std::string& why) {
      throw Error(path_, data.Mark().line + 1, sensor_ + ".T_BS.data: " + why);
    };
    if (m.data.size() != 16) bad("expected 16 numbers, got " + std::to_string(m.data.size()));
    const Eigen::Matrix4d M = Eigen::Map<const Eigen::Matrix4d>(m.data.data()).transpose();
    if (!M.allFinite()) bad("numbers must be finite");
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
        R.determinant() < 0.0)
      bad("the rotation block is not a rotation (orthonormal, det +1)");
    if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12)
      bad("the last row must be 0 0 0 1");
    Eigen::Isometry3d T;
    T.matrix() = M;
    return T;
  }

 private:
  std::string path_, sensor_;
  YAML::Node root_;
};

std::string sensorName(const std::string& path) {
  return std::filesystem::path(path).parent_path().filename().string();
}

void setIfGiven(double given, double* field) {
  if (!std::isnan(given)) *field = given;
}

std::string list(const double* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + csv::formatDouble(v[i]);
  return s + "]";
}

std::string transformYaml(const Eigen::Isometry3d& T) {
  const Eigen::Matrix4d& M = T.matrix();
  std::string s = "T_BS:\n  cols: 4\n  rows: 4\n  data: [";
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      s += csv::formatDouble(M(r, c));
      if (c < 3) s += ", ";
    }
    s += r < 3 ? ",\n         " : "]\n";
  }
  return s;
}

}  // namespace

std::optional<Eigen::Isometry3d> readCameraYaml(const std::string& path, CameraOptions* camera) {
  const YamlFile file(path, sensorName(path));
  CameraYaml y;
  file.read(y);
  if (!y.resolution.empty()) {
    file.expectSize("resolution", y.resolution, 2);
    for (double v : y.resolution)
      if (v != std::floor(v) || v > 1e5) file.fail("resolution", "expected whole pixel counts");
    camera->width = static_cast<int>(y.resolution[0]);
    camera->height = static_cast<int>(y.resolution[1]);
  }
  if (!y.intrinsics.empty()) {
    file.expectSize("intrinsics", y.intrinsics, 4);
    camera->fx = y.intrinsics[0];
    camera->fy = y.intrinsics[1];
    camera->cx = y.intrinsics[2];
    camera->cy = y.intrinsics[3];
    // Keeps the printed field of view consistent with the explicit focal length.
    camera->horizontal_fov_deg = 2.0 * std::atan(0.5 * camera->width / camera->fx) * 180.0 / M_PI;
    // A focal length of a few 1e-300 pixels passes "positive" but is no camera: its field of
    // view rounds to 180 degrees, which the config's camera section refuses.
    if (!(camera->horizontal_fov_deg > 0.0 && camera->horizontal_fov_deg < 180.0))
      file.fail("intrinsics", "fu gives no field of view inside (0, 180) degrees");
  }
  if (!y.distortion_coefficients.empty()) {
    file.expectSize("distortion_coefficients", y.distortion_coefficients, 4);
    camera->distortion = Eigen::Map<const Eigen::Vector4d>(y.distortion_coefficients.data());
  }
  setIfGiven(y.rate_hz, &camera->rate_hz);
  setIfGiven(y.pixel_noise_sigma, &camera->pixel_noise_sigma);
  return file.transform(y.T_BS);
}

std::optional<Eigen::Isometry3d> readImuYaml(const std::string& path, ImuOptions* imu,
                                             Eigen::Vector3d* gravity_W) {
  const YamlFile file(path, sensorName(path));
  ImuYaml y;
  file.read(y);
  setIfGiven(y.rate_hz, &imu->rate_hz);
  setIfGiven(y.gyroscope_noise_density, &imu->gyro_noise_density);
  setIfGiven(y.gyroscope_random_walk, &imu->gyro_random_walk);
  setIfGiven(y.accelerometer_noise_density, &imu->accel_noise_density);
  setIfGiven(y.accelerometer_random_walk, &imu->accel_random_walk);
  if (!y.gravity_W.empty()) {
    file.expectSize("gravity_W", y.gravity_W, 3);
    const Eigen::Vector3d g = Eigen::Map<const Eigen::Vector3d>(y.gravity_W.data());
    if (!g.allFinite()) file.fail("gravity_W", "must be finite");
    *gravity_W = g;
  }
  return file.transform(y.T_BS);
}

std::optional<Eigen::Isometry3d> readLrfYaml(const std::string& path, LrfOptions* lrf) {
  const YamlFile file(path, sensorName(path));
  LrfYaml y;
  file.read(y);
  setIfGiven(y.rate_hz, &lrf->rate_hz);
  setIfGiven(y.sigma, &lrf->sigma);
  setIfGiven(y.min_range, &lrf->min_range);
  setIfGiven(y.max_range, &lrf->max_range);
  if (!(lrf->min_range < lrf->max_range))
    file.fail(std::isnan(y.max_range) ? "min_range" : "max_range",
              "min_range must be below max_range");
  return file.transform(y.T_BS);
}

std::string cameraYaml(const CameraOptions& options, const Eigen::Isometry3d& T_BC) {
  const PinholeCamera cam = options.camera();
  const double intrinsics[4] = {cam.fx(), cam.fy(), cam.cx(), cam.cy()};
  std::ostringstream s;
  s << "# Camera in the EuRoC/ASL sensor.yaml layout, written by sirvio.\n"
    << "sensor_type: camera\n"
    << "comment: sirvio cam0\n\n"
    << "# Sensor extrinsics wrt. the body-frame.\n"
    << transformYaml(T_BC) << "\n"
    << "# Camera specific definitions.\n"
    << "rate_hz: " << csv::formatDouble(options.rate_hz) << "\n"
    << "resolution: [" << options.width << ", " << options.height << "]\n"
    << "camera_model: pinhole\n"
    << "intrinsics: " << list(intrinsics, 4) << "  # fu, fv, cu, cv\n"
    << "distortion_model: radial-tangential\n"
    << "distortion_coefficients: " << list(options.distortion.data(), 4) << "  # k1, k2, p1, p2\n"
    << "pixel_noise_sigma: " << csv::formatDouble(options.pixel_noise_sigma)
    << "  # sirvio: feature noise, pixels\n";
  return s.str();
}

std::string imuYaml(const ImuOptions& imu, const Eigen::Vector3d& gravity_W,
                    const Eigen::Isometry3d& T_BI) {
  std::ostringstream s;
  s << "# IMU in the EuRoC/ASL sensor.yaml layout, written by sirvio.\n"
    << "sensor_type: imu\n"
    << "comment: sirvio imu0\n\n"
    << "# Sensor extrinsics wrt. the body-frame.\n"
    << transformYaml(T_BI)
    << "rate_hz: " << csv::formatDouble(imu.rate_hz) << "\n\n"
    << "# inertial sensor noise model parameters (static)\n"
    << "gyroscope_noise_density: " << csv::formatDouble(imu.gyro_noise_density)
    << "  # rad/s/sqrt(Hz)\n"
    << "gyroscope_random_walk: " << csv::formatDouble(imu.gyro_random_walk)
    << "  # rad/s^2/sqrt(Hz)\n"
    << "accelerometer_noise_density: " << csv::formatDouble(imu.accel_noise_density)
    << "  # m/s^2/sqrt(Hz)\n"
    << "accelerometer_random_walk: " << csv::formatDouble(imu.accel_random_walk)
    << "  # m/s^3/sqrt(Hz)\n"
    << "gravity_W: " << list(gravity_W.data(), 3) << "  # sirvio: m/s^2 in the world frame\n";
  return s.str();
}

std::string lrfYaml(const LrfOptions& lrf, const Eigen::Isometry3d& T_BL) {
  std::ostringstream s;
  s << "# 1-D laser range finder, written by sirvio; the beam is the sensor's z axis.\n"
    << "sensor_type: lrf\n"
    << "comment: sirvio lrf0\n\n"
    << "# Sensor extrinsics wrt. the body-frame.\n"
    << transformYaml(T_BL)
    << "rate_hz: " << csv::formatDouble(lrf.rate_hz) << "\n"
    << "sigma: " << csv::formatDouble(lrf.sigma) << "  # m\n"
    << "min_range: " << csv::formatDouble(lrf.min_range) << "  # m\n"
    << "max_range: " << csv::formatDouble(lrf.max_range) << "  # m\n";
  return s.str();
}

}  // namespace sirvio

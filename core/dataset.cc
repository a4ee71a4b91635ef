#include "core/dataset.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/csv.h"
#include "core/error.h"
#include "core/sensor_yaml.h"

namespace fs = std::filesystem;

namespace sirvio {

namespace {

const char* const kImuHeader = "#timestamp [ns],w_x [rad/s],w_y [rad/s],w_z [rad/s],"
                               "a_x [m/s^2],a_y [m/s^2],a_z [m/s^2]";
const char* const kCamHeader = "#timestamp [ns],filename";
const char* const kLrfHeader = "#timestamp [ns],range [m]";
const char* const kGroundTruthHeader =
    "#timestamp [ns],p_x [m],p_y [m],p_z [m],q_w,q_x,q_y,q_z,v_x [m/s],v_y [m/s],v_z [m/s],"
    "b_w_x [rad/s],b_w_y [rad/s],b_w_z [rad/s],b_a_x [m/s^2],b_a_y [m/s^2],b_a_z [m/s^2]";

std::string requireFolder(const fs::path& folder) {
  if (!fs::is_directory(folder)) throw Error(folder.string(), 0, "required folder is missing");
  return folder.string();
}

std::string requireFile(const fs::path& file) {
  if (!fs::is_regular_file(file)) throw Error(file.string(), 0, "required file is missing");
  return file.string();
}

// Strictly increasing timestamps per stream, as integers and in seconds (csv::Reader::expectAfter).
void checkIncreasing(const csv::Reader& in, int64_t ns, const std::vector<int64_t>& previous) {
  if (!previous.empty()) in.expectAfter(ns, previous.back());
}

Eigen::Vector3d vector3At(const csv::Reader& in, size_t first, const char* name) {
  return {in.doubleAt(first, name), in.doubleAt(first + 1, name), in.doubleAt(first + 2, name)};
}

// An image name of cam0/data.csv must name a file inside cam0/data/: a relative path with no
// ".." component and no control byte (a NUL would cut the name the OS sees short).
void checkImageName(const csv::Reader& in, std::string_view name) {
  if (name.empty()) in.fail("empty image file name");
  for (const char c : name)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      in.fail("image file name holds a control byte");
  if (name.front() == '/')
    in.fail("image file name must be relative to cam0/data/, got an absolute path");
  for (const fs::path& part : fs::path(std::string(name)))
    if (part == "..")
      in.fail("image file name must stay inside cam0/data/, it has a '..' component");
}

struct ImageEntry {
  std::string file;
  int line = 0;
};

}  // namespace

struct DatasetReader::Impl {
  fs::path mav0;
  std::string cam_csv;
  SensorOptions sensors;
  bool has_range = false;
  std::vector<int64_t> imu_ns, image_ns, range_ns;
  std::vector<ImuSample> imu;
  std::vector<ImageEntry> images;
  std::vector<RangeSample> ranges;
  std::vector<NavState> ground_truth;
  size_t next_imu = 0, next_image = 0, next_range = 0;

  void readImu(const std::string& path) {
    csv::Reader in(path);
    while (in.next()) {
      in.expectColumns(7);
      const int64_t ns = in.timestampAt(0);
      checkIncreasing(in, ns, imu_ns);
      ImuSample s;
      s.t = toSeconds(ns);
      s.gyro = vector3At(in, 1, "gyro");
      s.accel = vector3At(in, 4, "accel");
      imu_ns.push_back(ns);
      imu.push_back(s);
    }
  }

  void readImages(const std::string& path) {
    csv::Reader in(path);
    while (in.next()) {
      in.expectColumns(2);
      const int64_t ns = in.timestampAt(0);
      checkIncreasing(in, ns, image_ns);
      checkImageName(in, in.field(1));
      image_ns.push_back(ns);
      images.push_back({std::string(in.field(1)), in.line()});
    }
  }

  void readRanges(const std::string& path) {
    csv::Reader in(path);
    while (in.next()) {
      in.expectColumns(2);
      const int64_t ns = in.timestampAt(0);
      checkIncreasing(in, ns, range_ns);
      const double range = in.doubleAt(1, "range");
      if (!(range > 0.0)) in.fail("range must be positive, got " + std::string(in.field(1)));
      range_ns.push_back(ns);
      ranges.push_back({toSeconds(ns), range});
    }
  }

  // EuRoC's 17 columns (t, p, q w-x-y-z, v, b_w, b_a) or the 8 of (t, p, q); velocity and
  // biases of the short form are zero.
  void readGroundTruth(const std::string& path) {
    csv::Reader in(path);
    std::vector<int64_t> times;
    size_t columns = 0;
    while (in.next()) {
      if (columns == 0) {
        if (in.columns() != 17 && in.columns() != 8)
          in.fail("expected 17 columns (t, p, q, v, b_w, b_a) or 8 (t, p, q), got " +
                  std::to_string(in.columns()));
        columns = in.columns();
      }
      in.expectColumns(columns);
      const int64_t ns = in.timestampAt(0);
      checkIncreasing(in, ns, times);
      times.push_back(ns);
      NavState s;
      s.t = toSeconds(ns);
      s.p_WI = vector3At(in, 1, "position");
      s.q_WI = Eigen::Quaterniond(in.doubleAt(4, "q_w"), in.doubleAt(5, "q_x"),
                                  in.doubleAt(6, "q_y"), in.doubleAt(7, "q_z"));
      const double norm = s.q_WI.norm();
      if (std::abs(norm - 1.0) > 1e-3)
        in.fail("quaternion norm " + csv::formatDouble(norm) + " is not 1");
      // Files print about 6 to 17 digits; a quaternion that is unit to round-off stays
      // bit-identical, anything coarser is renormalized.
      if (std::abs(norm - 1.0) > 1e-12) s.q_WI.normalize();
      if (columns == 17) {
        s.v_WI = vector3At(in, 8, "velocity");
        s.b_g = vector3At(in, 11, "gyro bias");
        s.b_a = vector3At(in, 14, "accel bias");
      }
      ground_truth.push_back(s);
    }
  }

  cv::Mat loadImage(size_t i) const {
    const ImageEntry& entry = images[i];
    const fs::path file = mav0 / "cam0" / "data" / entry.file;
    if (!fs::is_regular_file(file))
      throw Error(cam_csv, entry.line, "image file " + file.string() + " does not exist");
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
    if (image.empty())
      throw Error(cam_csv, entry.line, "cannot read image file " + file.string());
    if (image.depth() != CV_8U)
      throw Error(cam_csv, entry.line, "image " + file.string() + " is not 8-bit");
    if (image.channels() == 3) {
      cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
    } else if (image.channels() == 4) {
      cv::cvtColor(image, image, cv::COLOR_BGRA2GRAY);
    } else if (image.channels() != 1) {
      throw Error(cam_csv, entry.line,
                  "image " + file.string() + " has " + std::to_string(image.channels()) +
                      " channels; expected grey");
    }
    const CameraOptions& cam = sensors.camera;
    if (image.cols != cam.width || image.rows != cam.height)
      throw Error(cam_csv, entry.line,
                  "image " + file.string() + " is " + std::to_string(image.cols) + "x" +
                      std::to_string(image.rows) + ", cam0/sensor.yaml says " +
                      std::to_string(cam.width) + "x" + std::to_string(cam.height));
    return image;
  }
};

DatasetReader::DatasetReader(const std::string& root) : DatasetReader(root, SensorOptions{}) {}

DatasetReader::DatasetReader(const std::string& root, const SensorOptions& defaults)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  if (!fs::is_directory(root)) throw Error(root, 0, "dataset folder not found");
  if (fs::is_directory(fs::path(root) / "mav0"))
    d.mav0 = fs::path(root) / "mav0";
  else if (fs::is_directory(fs::path(root) / "imu0") || fs::is_directory(fs::path(root) / "cam0"))
    d.mav0 = root;
  else
    throw Error((fs::path(root) / "mav0").string(), 0, "required folder is missing");

  const fs::path imu0 = requireFolder(d.mav0 / "imu0");
  const fs::path cam0 = requireFolder(d.mav0 / "cam0");
  requireFolder(cam0 / "data");
  const fs::path lrf0 = d.mav0 / "lrf0";
  d.has_range = fs::is_directory(lrf0);

  // T_IC = T_BI⁻¹ T_BC and T_CL = T_IC⁻¹ T_IL with T_IL = T_BI⁻¹ T_BL; a sensor.yaml without
  // T_BS keeps the default extrinsics.
  d.sensors = defaults;
  SensorOptions& s = d.sensors;
  const Eigen::Isometry3d T_BI =
      readImuYaml(requireFile(imu0 / "sensor.yaml"), &s.imu, &s.gravity_W)
          .value_or(Eigen::Isometry3d::Identity());
  const Eigen::Isometry3d T_BC =
      readCameraYaml(requireFile(cam0 / "sensor.yaml"), &s.camera).value_or(T_BI * s.camera.T_IC);
  s.camera.T_IC = T_BI.inverse() * T_BC;
  if (d.has_range) {
    const Eigen::Isometry3d T_BL =
        readLrfYaml(requireFile(lrf0 / "sensor.yaml"), &s.lrf).value_or(T_BC * s.lrf.T_CL);
    s.lrf.T_CL = s.camera.T_IC.inverse() * (T_BI.inverse() * T_BL);
  }
  s.validate((cam0 / "sensor.yaml").string());

  d.readImu(requireFile(imu0 / "data.csv"));
  d.cam_csv = requireFile(cam0 / "data.csv");
  d.readImages(d.cam_csv);
  if (d.has_range) d.readRanges(requireFile(lrf0 / "data.csv"));
  const fs::path gt = d.mav0 / "state_groundtruth_estimate0" / "data.csv";
  if (fs::is_regular_file(gt)) d.readGroundTruth(gt.string());
}

DatasetReader::~DatasetReader() = default;
DatasetReader::DatasetReader(DatasetReader&&) noexcept = default;
DatasetReader& DatasetReader::operator=(DatasetReader&&) noexcept = default;

const SensorOptions& DatasetReader::sensors() const { return impl_->sensors; }
bool DatasetReader::hasRange() const { return impl_->has_range; }
bool DatasetReader::hasGroundTruth() const { return !impl_->ground_truth.empty(); }
const std::vector<NavState>& DatasetReader::groundTruth() const { return impl_->ground_truth; }
size_t DatasetReader::imuCount() const { return impl_->imu.size(); }
size_t DatasetReader::imageCount() const { return impl_->images.size(); }
size_t DatasetReader::rangeCount() const { return impl_->ranges.size(); }

bool DatasetReader::next(DatasetEvent* event) {
  Impl& d = *impl_;
  const bool imu_left = d.next_imu < d.imu.size();
  const bool image_left = d.next_image < d.images.size();
  const bool range_left = d.next_range < d.ranges.size();
  if (!imu_left && !image_left && !range_left) return false;
  const int64_t kEnd = std::numeric_limits<int64_t>::max();
  const int64_t t_imu = imu_left ? d.imu_ns[d.next_imu] : kEnd;
  const int64_t t_image = image_left ? d.image_ns[d.next_image] : kEnd;
  const int64_t t_range = range_left ? d.range_ns[d.next_range] : kEnd;
  // Ties: IMU, then range, then image.
  if (imu_left && t_imu <= t_image && t_imu <= t_range) {
    event->kind = DatasetEvent::Kind::kImu;
    event->imu = d.imu[d.next_imu++];
  } else if (range_left && t_range <= t_image) {
    event->kind = DatasetEvent::Kind::kRange;
    event->range = d.ranges[d.next_range++];
  } else {
    event->kind = DatasetEvent::Kind::kImage;
    event->image.t = toSeconds(t_image);
    event->image.image = d.loadImage(d.next_image);
    ++d.next_image;
  }
  return true;
}

struct DatasetWriter::Impl {
  fs::path mav0;
  SensorOptions sensors;
  struct Stream {
    fs::path path;
    std::ofstream out;
    bool has_last = false;
    int64_t last_ns = 0;
  };
  Stream imu, cam, lrf, gt;
  bool closed = false;

  void open(Stream& stream, const fs::path& path, const char* header) {
    fs::create_directories(path.parent_path());
    stream.path = path;
    stream.out.open(path);
    if (!stream.out) throw Error(path.string(), 0, "cannot create file");
    stream.out << header << "\n";
  }

  int64_t stamp(Stream& stream, double t) {
    if (closed) throw Error(stream.path.string(), 0, "dataset writer is already closed");
    if (!std::isfinite(t)) throw Error(stream.path.string(), 0, "time is not finite");
    const int64_t ns = toNanoseconds(t);
    if (stream.has_last && ns <= stream.last_ns)
      throw Error(stream.path.string(), 0,
                  "timestamp " + std::to_string(ns) + " ns is not after the previous " +
                      std::to_string(stream.last_ns) + " ns");
    stream.has_last = true;
    stream.last_ns = ns;
    return ns;
  }

  void finish(Stream& stream) {
    if (!stream.out.is_open()) return;
    stream.out.flush();
    const bool ok = static_cast<bool>(stream.out);
    stream.out.close();
    if (!ok) throw Error(stream.path.string(), 0, "write failed");
  }
};

namespace {

// A dataset's lrf0/sensor.yaml states the rate the readings have, never "0: the camera's".
LrfOptions lrfAsWritten(const SensorOptions& sensors) {
  LrfOptions lrf = sensors.lrf;
  lrf.rate_hz = sensors.lrfRateHz();
  return lrf;
}


void writeText(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) throw Error(path.string(), 0, "cannot write file");
}

void requireFinite(const fs::path& path, bool finite, const std::string& what, double t) {
  if (!finite)
    throw Error(path.string(), 0, what + " at t = " + csv::formatDouble(t) + " is not finite");
}

}  // namespace

DatasetWriter::DatasetWriter(const std::string& root, const SensorOptions& sensors,
                             bool overwrite)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  sensors.validate(root);
  d.sensors = sensors;
  d.mav0 = fs::path(root) / "mav0";
  if (fs::exists(root) && !overwrite)
    throw Error(root, 0, "dataset folder exists; pass overwrite to replace its mav0/");
  try {
    // Only what this writer would rewrite goes; anything else beside mav0/ stays.
    if (overwrite) fs::remove_all(d.mav0);
    fs::create_directories(d.mav0 / "imu0");
    fs::create_directories(d.mav0 / "cam0" / "data");
  } catch (const fs::filesystem_error& e) {
    throw Error(root, 0, std::string("cannot create the dataset folders: ") + e.what());
  }
  writeText(d.mav0 / "imu0" / "sensor.yaml",
            imuYaml(sensors.imu, sensors.gravity_W, Eigen::Isometry3d::Identity()));
  writeText(d.mav0 / "cam0" / "sensor.yaml", cameraYaml(sensors.camera, sensors.camera.T_IC));
  d.open(d.imu, d.mav0 / "imu0" / "data.csv", kImuHeader);
  d.open(d.cam, d.mav0 / "cam0" / "data.csv", kCamHeader);
}

DatasetWriter::~DatasetWriter() {
  try {
    close();
  } catch (const Error&) {
    // A destructor cannot report; close() is the call that does.
  }
}

void DatasetWriter::addImu(const ImuSample& s) {
  Impl& d = *impl_;
  requireFinite(d.imu.path, s.gyro.allFinite() && s.accel.allFinite(), "IMU sample", s.t);
  const int64_t ns = d.stamp(d.imu, s.t);
  d.imu.out << ns;
  for (int i = 0; i < 3; ++i) d.imu.out << ',' << csv::formatDouble(s.gyro[i]);
  for (int i = 0; i < 3; ++i) d.imu.out << ',' << csv::formatDouble(s.accel[i]);
  d.imu.out << '\n';
}

void DatasetWriter::addImage(const ImageFrame& frame) {
  Impl& d = *impl_;
  const CameraOptions& cam = d.sensors.camera;
  if (frame.image.type() != CV_8UC1 || frame.image.cols != cam.width ||
      frame.image.rows != cam.height)
    throw Error(d.cam.path.string(), 0,
                "image at t = " + csv::formatDouble(frame.t) + " must be 8-bit grey " +
                    std::to_string(cam.width) + "x" + std::to_string(cam.height));
  const int64_t ns = d.stamp(d.cam, frame.t);
  const std::string name = std::to_string(ns) + ".png";
  const fs::path file = d.mav0 / "cam0" / "data" / name;
  if (!cv::imwrite(file.string(), frame.image)) throw Error(file.string(), 0, "cannot write image");
  d.cam.out << ns << ',' << name << '\n';
}

void DatasetWriter::addRange(const RangeSample& s) {
  Impl& d = *impl_;
  if (!d.lrf.out.is_open()) {
    const fs::path lrf0 = d.mav0 / "lrf0";
    fs::create_directories(lrf0);
    writeText(lrf0 / "sensor.yaml",
              lrfYaml(lrfAsWritten(d.sensors), d.sensors.camera.T_IC * d.sensors.lrf.T_CL));
    d.open(d.lrf, lrf0 / "data.csv", kLrfHeader);
  }
  if (!(std::isfinite(s.range) && s.range > 0.0))
    throw Error(d.lrf.path.string(), 0,
                "range at t = " + csv::formatDouble(s.t) + " must be positive and finite");
  const int64_t ns = d.stamp(d.lrf, s.t);
  d.lrf.out << ns << ',' << csv::formatDouble(s.range) << '\n';
}

void DatasetWriter::addGroundTruth(const NavState& s) {
  Impl& d = *impl_;
  if (!d.gt.out.is_open())
    d.open(d.gt, d.mav0 / "state_groundtruth_estimate0" / "data.csv", kGroundTruthHeader);
  requireFinite(d.gt.path,
                s.p_WI.allFinite() && s.q_WI.coeffs().allFinite() && s.v_WI.allFinite() &&
                    s.b_g.allFinite() && s.b_a.allFinite(),
                "ground truth", s.t);
  const int64_t ns = d.stamp(d.gt, s.t);
  const double values[16] = {s.p_WI.x(),  s.p_WI.y(),  s.p_WI.z(),  s.q_WI.w(),
                             s.q_WI.x(),  s.q_WI.y(),  s.q_WI.z(),  s.v_WI.x(),
                             s.v_WI.y(),  s.v_WI.z(),  s.b_g.x(),   s.b_g.y(),
                             s.b_g.z(),   s.b_a.x(),   s.b_a.y(),   s.b_a.z()};
  d.gt.out << ns;
  for (double v : values) d.gt.out << ',' << csv::formatDouble(v);
  d.gt.out << '\n';
}

void DatasetWriter::close() {
  Impl& d = *impl_;
  if (d.closed) return;
  d.closed = true;
  d.finish(d.imu);
  d.finish(d.cam);
  d.finish(d.lrf);
  d.finish(d.gt);
}

}  // namespace sirvio

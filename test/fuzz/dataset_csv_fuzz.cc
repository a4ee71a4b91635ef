// DatasetReader (core/dataset.h), one CSV at a time: a valid 16x16 dataset written once by
// DatasetWriter, then for every input the harness's CSV (SIRVIO_FUZZ_HARNESS names it) is
// replaced by the fuzzed bytes and the whole dataset is read and streamed with next().
// Invariants: counts match the streamed events; per stream the times strictly increase;
// IMU values, ranges and ground truth are finite, ranges positive, ground-truth quaternions
// unit; ground truth in 8 columns has zero velocity and biases; every image has the size
// cam0/sensor.yaml gives; no image comes from outside cam0/data/ (the template holds
// readable 16x16 images of another grey level at mav0/cam0/outside.png and
// mav0/outside.png, which "../outside.png" or "../../outside.png" would reach).
#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/csv.h"
#include "core/dataset.h"
#include "test/fuzz/fuzz_support.h"

using namespace sirvio;
namespace fs = std::filesystem;

namespace {

const std::string kHarness = SIRVIO_FUZZ_HARNESS;

constexpr int kInsideGrey = 128, kOutsideGrey = 7;

// The dataset every input starts from; one image at 1 ms (cam0/data/1000000.png).
const std::string& templateDataset() {
  static const std::string root = [] {
    const std::string r = fuzz::scratchDir() + "/dataset";
    SensorOptions sensors;
    sensors.camera.width = 16;
    sensors.camera.height = 16;
    DatasetWriter w(r, sensors, true);
    for (int k = 0; k <= 4; ++k) {
      ImuSample s;
      s.t = toSeconds(k * 500000);
      s.accel = Eigen::Vector3d(0.0, 0.0, 3.721);
      w.addImu(s);
    }
    w.addImage({toSeconds(1000000), cv::Mat(16, 16, CV_8UC1, cv::Scalar(kInsideGrey))});
    w.addRange({toSeconds(1000000), 100.0});
    NavState gt;
    gt.t = toSeconds(1000000);
    w.addGroundTruth(gt);
    w.close();
    const cv::Mat outside(16, 16, CV_8UC1, cv::Scalar(kOutsideGrey));
    for (const char* name : {"mav0/cam0/outside.png", "mav0/outside.png", "outside.png"})
      cv::imwrite((fs::path(r) / name).string(), outside);
    return r;
  }();
  return root;
}

std::string fuzzedFile(const std::string& root) {
  const fs::path mav0 = fs::path(root) / "mav0";
  if (kHarness == "dataset_imu") return (mav0 / "imu0" / "data.csv").string();
  if (kHarness == "dataset_camera") return (mav0 / "cam0" / "data.csv").string();
  if (kHarness == "dataset_lrf") return (mav0 / "lrf0" / "data.csv").string();
  return (mav0 / "state_groundtruth_estimate0" / "data.csv").string();
}

// Columns of the first data row, as csv::Reader splits it (0 when there is none).
size_t firstRowColumns(const std::string& path) {
  size_t columns = 0;
  try {
    csv::Reader in(path);
    if (in.next()) columns = in.columns();
  } catch (const Error&) {
  }
  return columns;
}

void checkGroundTruth(const DatasetReader& reader, size_t columns) {
  const std::vector<NavState>& gt = reader.groundTruth();
  for (size_t i = 0; i < gt.size(); ++i) {
    const NavState& s = gt[i];
    FUZZ_EXPECT(std::isfinite(s.t), "ground-truth time not finite");
    if (i > 0) FUZZ_EXPECT(s.t > gt[i - 1].t, "ground-truth times do not increase");
    FUZZ_EXPECT(s.p_WI.allFinite() && s.v_WI.allFinite() && s.b_g.allFinite() &&
                    s.b_a.allFinite() && s.q_WI.coeffs().allFinite(),
                "ground truth not finite");
    FUZZ_EXPECT(std::abs(s.q_WI.norm() - 1.0) < 1e-9, "ground-truth quaternion is not unit");
    if (columns == 8)
      FUZZ_EXPECT(s.v_WI.isZero(0.0) && s.b_g.isZero(0.0) && s.b_a.isZero(0.0),
                  "8-column ground truth with velocity or biases");
  }
}

void streamAll(DatasetReader& reader) {
  size_t imu = 0, images = 0, ranges = 0;
  double last_imu = -INFINITY, last_image = -INFINITY, last_range = -INFINITY, last = -INFINITY;
  DatasetEvent e;
  while (reader.next(&e)) {
    double t = 0.0;
    switch (e.kind) {
      case DatasetEvent::Kind::kImu:
        t = e.imu.t;
        FUZZ_EXPECT(e.imu.gyro.allFinite() && e.imu.accel.allFinite(), "IMU sample not finite");
        FUZZ_EXPECT(t > last_imu, "IMU times do not increase");
        last_imu = t;
        ++imu;
        break;
      case DatasetEvent::Kind::kImage:
        t = e.image.t;
        FUZZ_EXPECT(t > last_image, "image times do not increase");
        FUZZ_EXPECT(e.image.image.type() == CV_8UC1 &&
                        e.image.image.cols == reader.sensors().camera.width &&
                        e.image.image.rows == reader.sensors().camera.height,
                    "image of the wrong type or size");
        FUZZ_EXPECT(e.image.image.at<uint8_t>(0, 0) != kOutsideGrey,
                    "an image was read from outside cam0/data/");
        last_image = t;
        ++images;
        break;
      case DatasetEvent::Kind::kRange:
        t = e.range.t;
        FUZZ_EXPECT(std::isfinite(e.range.range) && e.range.range > 0.0, "range not positive");
        FUZZ_EXPECT(t > last_range, "range times do not increase");
        last_range = t;
        ++ranges;
        break;
    }
    FUZZ_EXPECT(std::isfinite(t), "event time not finite");
    FUZZ_EXPECT(t >= last, "events out of time order");
    last = t;
  }
  FUZZ_EXPECT(imu == reader.imuCount() && images == reader.imageCount() &&
                  ranges == reader.rangeCount(),
              "streamed events differ from the counts");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& root = templateDataset();
  const std::string file = fuzzedFile(root);
  fuzz::writeFile(file, data, size);
  std::optional<DatasetReader> reader;
  if (!fuzz::readsOrRejects([&] { reader.emplace(root); }, file)) return 0;
  checkGroundTruth(*reader, kHarness.rfind("dataset_groundtruth", 0) == 0 ? firstRowColumns(file) : 17);
  // An image that cannot be read (a name the CSV made up) is an Error naming cam0/data.csv.
  fuzz::readsOrRejects([&] { streamAll(*reader); }, "cam0/data.csv");
  return 0;
}

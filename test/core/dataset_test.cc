#include "core/dataset.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <random>

#include "core/so3.h"
#include "test/core/test_files.h"

namespace sirvio {
namespace {

using test::TempDir;
namespace fs = std::filesystem;

constexpr int kWidth = 64, kHeight = 48;

Eigen::Isometry3d randomPose(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = so3::Exp(Eigen::Vector3d(n(rng), n(rng), n(rng)));
  T.translation() = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.1;
  return T;
}

SensorOptions testSensors() {
  std::mt19937_64 rng(11);
  SensorOptions s;
  s.camera.width = kWidth;
  s.camera.height = kHeight;
  s.camera.fx = 50.123456789012345;
  s.camera.fy = 49.87654321;
  s.camera.cx = 31.7;
  s.camera.cy = 23.9;
  s.camera.distortion = Eigen::Vector4d(-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05);
  s.camera.rate_hz = 10.0;
  s.camera.pixel_noise_sigma = 0.7;
  s.camera.T_IC = randomPose(rng);
  s.imu.rate_hz = 200.0;
  s.imu.gyro_noise_density = 1.6968e-04;
  s.imu.gyro_random_walk = 1.9393e-05;
  s.imu.accel_noise_density = 2.0e-3;
  s.imu.accel_random_walk = 3.0e-3;
  s.lrf.sigma = 0.9;
  s.lrf.min_range = 5.0;
  s.lrf.max_range = 13000.0;
  s.lrf.rate_hz = 10.0;
  s.lrf.T_CL = randomPose(rng);
  s.gravity_W = Eigen::Vector3d(0.01, -0.02, -3.721);
  return s;
}

struct Recorded {
  std::vector<ImuSample> imu;
  std::vector<ImageFrame> images;
  std::vector<RangeSample> ranges;
  std::vector<NavState> ground_truth;
};

// One second at 200 Hz IMU, 10 Hz images and ranges (at the image times, so that ties are
// exercised), 100 Hz ground truth; every value a full-precision random double.
Recorded writeDataset(const std::string& root, const SensorOptions& sensors,
                      bool overwrite = false) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_int_distribution<int> pixel(0, 255);
  Recorded r;
  DatasetWriter writer(root, sensors, overwrite);
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.5 + k * 0.005;
    ImuSample s{t, Eigen::Vector3d(n(rng), n(rng), n(rng)),
                Eigen::Vector3d(n(rng), n(rng), n(rng) - 3.721)};
    writer.addImu(s);
    r.imu.push_back(s);
    if (k % 20 == 0) {
      ImageFrame f{t, cv::Mat(kHeight, kWidth, CV_8UC1)};
      for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) f.image.at<uint8_t>(y, x) = pixel(rng);
      writer.addImage(f);
      r.images.push_back(f);
      RangeSample range{t, 1000.0 + 100.0 * n(rng)};
      writer.addRange(range);
      r.ranges.push_back(range);
    }
    if (k % 2 == 1) {
      NavState g;
      g.t = t;
      g.p_WI = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 1000.0;
      g.v_WI = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 50.0;
      g.q_WI = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
      g.b_g = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 1e-3;
      g.b_a = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 1e-2;
      writer.addGroundTruth(g);
      r.ground_truth.push_back(g);
    }
  }
  writer.close();
  return r;
}

std::vector<DatasetEvent> readAll(DatasetReader& reader) {
  std::vector<DatasetEvent> events;
  DatasetEvent e;
  while (reader.next(&e)) events.push_back(e);
  return events;
}

TEST(Dataset, TimeConversionRoundTripsNanoseconds) {
  for (int64_t ns : {int64_t{0}, int64_t{1}, int64_t{5000000}, int64_t{99999999999999},
                     int64_t{-3}, int64_t{123456789012345}})
    EXPECT_EQ(toNanoseconds(toSeconds(ns)), ns);
  EXPECT_EQ(toNanoseconds(0.005), 5000000);
  EXPECT_EQ(toSeconds(1500000000), 1.5);
}

TEST(Dataset, WriteReadRoundTripIsExact) {
  TempDir dir;
  const SensorOptions sensors = testSensors();
  const Recorded r = writeDataset(dir / "seq", sensors);

  DatasetReader reader(dir / "seq");
  ASSERT_TRUE(reader.hasRange());
  ASSERT_TRUE(reader.hasGroundTruth());
  EXPECT_EQ(reader.imuCount(), r.imu.size());
  EXPECT_EQ(reader.imageCount(), r.images.size());
  EXPECT_EQ(reader.rangeCount(), r.ranges.size());

  const SensorOptions& s = reader.sensors();
  EXPECT_EQ(s.camera.width, kWidth);
  EXPECT_EQ(s.camera.height, kHeight);
  EXPECT_EQ(s.camera.fx, sensors.camera.fx);
  EXPECT_EQ(s.camera.fy, sensors.camera.fy);
  EXPECT_EQ(s.camera.cx, sensors.camera.cx);
  EXPECT_EQ(s.camera.cy, sensors.camera.cy);
  EXPECT_EQ(s.camera.distortion, sensors.camera.distortion);
  EXPECT_EQ(s.camera.rate_hz, sensors.camera.rate_hz);
  EXPECT_EQ(s.camera.pixel_noise_sigma, sensors.camera.pixel_noise_sigma);
  // With imu0's T_BS the identity, T_IC is cam0's T_BS unchanged.
  EXPECT_EQ(s.camera.T_IC.matrix(), sensors.camera.T_IC.matrix());
  // T_CL goes through T_BL = T_IC·T_CL and back: exact up to the products' round-off.
  EXPECT_LT((s.lrf.T_CL.matrix() - sensors.lrf.T_CL.matrix()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_EQ(s.imu.rate_hz, sensors.imu.rate_hz);
  EXPECT_EQ(s.imu.gyro_noise_density, sensors.imu.gyro_noise_density);
  EXPECT_EQ(s.imu.gyro_random_walk, sensors.imu.gyro_random_walk);
  EXPECT_EQ(s.imu.accel_noise_density, sensors.imu.accel_noise_density);
  EXPECT_EQ(s.imu.accel_random_walk, sensors.imu.accel_random_walk);
  EXPECT_EQ(s.lrf.sigma, sensors.lrf.sigma);
  EXPECT_EQ(s.lrf.min_range, sensors.lrf.min_range);
  EXPECT_EQ(s.lrf.max_range, sensors.lrf.max_range);
  EXPECT_EQ(s.lrf.rate_hz, sensors.lrf.rate_hz);
  EXPECT_EQ(s.gravity_W, sensors.gravity_W);

  size_t i_imu = 0, i_image = 0, i_range = 0;
  for (const DatasetEvent& e : readAll(reader)) {
    switch (e.kind) {
      case DatasetEvent::Kind::kImu: {
        const ImuSample& want = r.imu.at(i_imu++);
        EXPECT_EQ(toNanoseconds(e.imu.t), toNanoseconds(want.t));
        EXPECT_EQ(e.imu.gyro, want.gyro);
        EXPECT_EQ(e.imu.accel, want.accel);
        break;
      }
      case DatasetEvent::Kind::kImage: {
        const ImageFrame& want = r.images.at(i_image++);
        EXPECT_EQ(toNanoseconds(e.image.t), toNanoseconds(want.t));
        ASSERT_EQ(e.image.image.type(), CV_8UC1);
        ASSERT_EQ(e.image.image.size(), want.image.size());
        EXPECT_EQ(cv::norm(e.image.image, want.image, cv::NORM_INF), 0.0);
        break;
      }
      case DatasetEvent::Kind::kRange: {
        const RangeSample& want = r.ranges.at(i_range++);
        EXPECT_EQ(toNanoseconds(e.range.t), toNanoseconds(want.t));
        EXPECT_EQ(e.range.range, want.range);
        break;
      }
    }
  }
  EXPECT_EQ(i_imu, r.imu.size());
  EXPECT_EQ(i_image, r.images.size());
  EXPECT_EQ(i_range, r.ranges.size());

  ASSERT_EQ(reader.groundTruth().size(), r.ground_truth.size());
  for (size_t i = 0; i < r.ground_truth.size(); ++i) {
    const NavState& got = reader.groundTruth()[i];
    const NavState& want = r.ground_truth[i];
    EXPECT_EQ(toNanoseconds(got.t), toNanoseconds(want.t));
    EXPECT_EQ(got.p_WI, want.p_WI);
    EXPECT_EQ(got.v_WI, want.v_WI);
    EXPECT_EQ(got.q_WI.coeffs(), want.q_WI.coeffs());
    EXPECT_EQ(got.b_g, want.b_g);
    EXPECT_EQ(got.b_a, want.b_a);
  }
}

TEST(Dataset, ReadsFromTheMav0FolderToo) {
  TempDir dir;
  writeDataset(dir / "seq", testSensors());
  DatasetReader reader(dir / "seq/mav0");
  EXPECT_EQ(reader.imuCount(), 201u);
}

TEST(Dataset, StreamsInTimeOrderImuThenRangeThenImageOnTies) {
  TempDir dir;
  writeDataset(dir / "seq", testSensors());
  DatasetReader reader(dir / "seq");
  const std::vector<DatasetEvent> events = readAll(reader);
  ASSERT_EQ(events.size(), 201u + 11u + 11u);
  auto timeOf = [](const DatasetEvent& e) {
    switch (e.kind) {
      case DatasetEvent::Kind::kImu: return toNanoseconds(e.imu.t);
      case DatasetEvent::Kind::kImage: return toNanoseconds(e.image.t);
      case DatasetEvent::Kind::kRange: return toNanoseconds(e.range.t);
    }
    return int64_t{0};
  };
  for (size_t i = 1; i < events.size(); ++i) {
    const int64_t a = timeOf(events[i - 1]), b = timeOf(events[i]);
    ASSERT_LE(a, b) << i;
    if (a == b) {
      // Only IMU → range → image is allowed at one instant.
      EXPECT_LT(static_cast<int>(events[i - 1].kind == DatasetEvent::Kind::kImu    ? 0
                                 : events[i - 1].kind == DatasetEvent::Kind::kRange ? 1
                                                                                    : 2),
                static_cast<int>(events[i].kind == DatasetEvent::Kind::kImu    ? 0
                                 : events[i].kind == DatasetEvent::Kind::kRange ? 1
                                                                                : 2))
          << i;
    }
  }
  // The first instant has all three.
  EXPECT_EQ(events[0].kind, DatasetEvent::Kind::kImu);
  EXPECT_EQ(events[1].kind, DatasetEvent::Kind::kRange);
  EXPECT_EQ(events[2].kind, DatasetEvent::Kind::kImage);
  EXPECT_EQ(events[3].kind, DatasetEvent::Kind::kImu);
  DatasetEvent e;
  EXPECT_FALSE(reader.next(&e));
}

TEST(Dataset, ImagesAreLoadedOnlyWhenReached) {
  TempDir dir;
  writeDataset(dir / "seq", testSensors());
  DatasetReader reader(dir / "seq");
  // Removing an image after the index is read fails only once next() reaches that image.
  const std::string last = "1500000000.png";
  ASSERT_TRUE(fs::remove(dir.path() / "seq/mav0/cam0/data" / last));
  DatasetEvent e;
  size_t events = 0;
  EXPECT_SIRVIO_ERROR(
      while (reader.next(&e))++ events, "cam0/data.csv:12", last, "does not exist");
  EXPECT_EQ(events, 201u + 11u + 10u);
}

TEST(Dataset, WriterRefusesAnExistingFolderUnlessOverwrite) {
  TempDir dir;
  const SensorOptions sensors = testSensors();
  writeDataset(dir / "seq", sensors);
  test::writeFile(dir.path() / "seq/notes.txt", "keep me");
  EXPECT_SIRVIO_ERROR(DatasetWriter(dir / "seq", sensors, false), "seq", "exists");
  {
    DatasetWriter writer(dir / "seq", sensors, true);
    writer.addImu({1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
    writer.close();
  }
  // Only mav0/ was replaced.
  EXPECT_EQ(test::readFile(dir.path() / "seq/notes.txt"), "keep me");
  DatasetReader reader(dir / "seq");
  EXPECT_EQ(reader.imuCount(), 1u);
  EXPECT_EQ(reader.imageCount(), 0u);
  EXPECT_FALSE(reader.hasRange());
  EXPECT_FALSE(reader.hasGroundTruth());
}

TEST(Dataset, WriterRejectsBadMeasurements) {
  TempDir dir;
  DatasetWriter writer(dir / "seq", testSensors(), false);
  writer.addImu({1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  EXPECT_SIRVIO_ERROR(writer.addImu({1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}),
                      "imu0/data.csv", "not after");
  EXPECT_SIRVIO_ERROR(writer.addImu({0.5, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}),
                      "not after");
  EXPECT_SIRVIO_ERROR(
      writer.addImu({2.0, Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d::Zero()}), "not finite");
  EXPECT_SIRVIO_ERROR(writer.addImage({1.0, cv::Mat(kHeight + 1, kWidth, CV_8UC1)}),
                      "cam0/data.csv", "64x48");
  EXPECT_SIRVIO_ERROR(writer.addImage({1.0, cv::Mat(kHeight, kWidth, CV_8UC3)}), "8-bit grey");
  EXPECT_SIRVIO_ERROR(writer.addRange({1.0, -2.0}), "lrf0/data.csv", "positive");
  EXPECT_SIRVIO_ERROR(writer.addRange({1.0, INFINITY}), "positive and finite");
  NavState bad;
  bad.p_WI.x() = NAN;
  EXPECT_SIRVIO_ERROR(writer.addGroundTruth(bad), "ground truth", "not finite");
  writer.close();
  EXPECT_SIRVIO_ERROR(writer.addImu({3.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}),
                      "closed");
}

// A folder as the EuRoC MAV dataset ships it: Unix-epoch nanoseconds, CRLF line ends, its
// sensor.yaml files verbatim, 752x480 images, the 8-column ground truth, no lrf0/.
class EurocStyleDataset : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path mav0 = dir_.path() / "MH_01_easy/mav0";
    test::writeFile(mav0 / "cam0/sensor.yaml",
                    "# General sensor definitions.\n"
                    "sensor_type: camera\n"
                    "comment: VI-Sensor cam0 (MT9M034)\n\n"
                    "# Sensor extrinsics wrt. the body-frame.\n"
                    "T_BS:\n"
                    "  cols: 4\n"
                    "  rows: 4\n"
                    "  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,\n"
                    "         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,\n"
                    "        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,\n"
                    "         0.0, 0.0, 0.0, 1.0]\n\n"
                    "# Camera specific definitions.\n"
                    "rate_hz: 20\n"
                    "resolution: [752, 480]\n"
                    "camera_model: pinhole\n"
                    "intrinsics: [458.654, 457.296, 367.215, 248.375] #fu, fv, cu, cv\n"
                    "distortion_model: radial-tangential\n"
                    "distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n");
    test::writeFile(mav0 / "imu0/sensor.yaml",
                    "#Default imu sensor yaml file\n"
                    "sensor_type: imu\n"
                    "comment: VI-Sensor IMU (ADIS16448)\n\n"
                    "# Sensor extrinsics wrt. the body-frame.\n"
                    "T_BS:\n"
                    "  cols: 4\n"
                    "  rows: 4\n"
                    "  data: [1.0, 0.0, 0.0, 0.0,\n"
                    "         0.0, 1.0, 0.0, 0.0,\n"
                    "         0.0, 0.0, 1.0, 0.0,\n"
                    "         0.0, 0.0, 0.0, 1.0]\n"
                    "rate_hz: 200\n\n"
                    "# inertial sensor noise model parameters (static)\n"
                    "gyroscope_noise_density: 1.6968e-04     # [ rad / s / sqrt(Hz) ]   ( gyro \"white noise\" )\n"
                    "gyroscope_random_walk: 1.9393e-05       # [ rad / s^2 / sqrt(Hz) ] ( gyro bias diffusion )\n"
                    "accelerometer_noise_density: 2.0000e-3  # [ m / s^2 / sqrt(Hz) ]   ( accel \"white noise\" )\n"
                    "accelerometer_random_walk: 3.0000e-3    # [ m / s^3 / sqrt(Hz) ]   ( accel bias diffusion )\n");
    test::writeFile(mav0 / "imu0/data.csv",
                    "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
                    "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\r\n"
                    "1403636579758555392,-0.099134701513277898,0.14730578886832138,0.02722713633111154,8.1476917083333333,-0.37592158333333331,-2.4026292499999999\r\n"
                    "1403636579763555584,-0.099134701513277898,0.13892797185263005,0.029321592434774695,8.033280791666666,-0.40861041666666664,-2.4026292499999999\r\n"
                    "1403636579768555520,-0.098436615478723247,0.12846519911777945,0.029321592434774695,7.8861810416666662,-0.42495483333333328,-2.4353180833333332\r\n");
    test::writeFile(mav0 / "cam0/data.csv",
                    "#timestamp [ns],filename\r\n"
                    "1403636579763555584,1403636579763555584.png\r\n"
                    "1403636579813555456,1403636579813555456.png\r\n");
    fs::create_directories(mav0 / "cam0/data");
    for (const char* name : {"1403636579763555584.png", "1403636579813555456.png"})
      ASSERT_TRUE(cv::imwrite((mav0 / "cam0/data" / name).string(),
                              cv::Mat(480, 752, CV_8UC1, cv::Scalar(90))));
    test::writeFile(mav0 / "state_groundtruth_estimate0/data.csv",
                    "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], "
                    "q_RS_y [], q_RS_z []\n"
                    "1403636580838555648,4.688319,-1.786938,0.783338,0.534108,-0.153029,-0.827383,-0.082152\n"
                    "1403636580843555328,4.688177,-1.786770,0.787350,0.534640,-0.152990,-0.826976,-0.082863\n");
    root_ = (dir_.path() / "MH_01_easy").string();
  }

  TempDir dir_;
  std::string root_;
};

TEST_F(EurocStyleDataset, Loads) {
  DatasetReader reader(root_);
  EXPECT_FALSE(reader.hasRange());
  EXPECT_EQ(reader.rangeCount(), 0u);
  EXPECT_EQ(reader.imuCount(), 3u);
  EXPECT_EQ(reader.imageCount(), 2u);

  const CameraOptions& cam = reader.sensors().camera;
  EXPECT_EQ(cam.width, 752);
  EXPECT_EQ(cam.height, 480);
  EXPECT_EQ(cam.fx, 458.654);
  EXPECT_EQ(cam.fy, 457.296);
  EXPECT_EQ(cam.cx, 367.215);
  EXPECT_EQ(cam.cy, 248.375);
  EXPECT_EQ(cam.distortion, Eigen::Vector4d(-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05));
  EXPECT_EQ(cam.rate_hz, 20.0);
  EXPECT_NEAR(cam.horizontal_fov_deg, 2.0 * std::atan(376.0 / 458.654) * 180.0 / M_PI, 1e-12);
  EXPECT_EQ(cam.T_IC(0, 1), -0.999880929698);
  EXPECT_EQ(cam.T_IC(2, 3), 0.00981073058949);
  const ImuOptions& imu = reader.sensors().imu;
  EXPECT_EQ(imu.gyro_noise_density, 1.6968e-04);
  EXPECT_EQ(imu.gyro_random_walk, 1.9393e-05);
  EXPECT_EQ(imu.accel_noise_density, 2.0e-3);
  EXPECT_EQ(imu.accel_random_walk, 3.0e-3);
  EXPECT_EQ(imu.rate_hz, 200.0);

  DatasetEvent e;
  ASSERT_TRUE(reader.next(&e));
  EXPECT_EQ(e.kind, DatasetEvent::Kind::kImu);
  EXPECT_EQ(e.imu.gyro.x(), -0.099134701513277898);
  EXPECT_EQ(e.imu.accel.z(), -2.4026292499999999);
  ASSERT_TRUE(reader.next(&e));
  EXPECT_EQ(e.kind, DatasetEvent::Kind::kImu);  // IMU first on the tie at ...763555584
  ASSERT_TRUE(reader.next(&e));
  ASSERT_EQ(e.kind, DatasetEvent::Kind::kImage);
  EXPECT_EQ(e.image.image.cols, 752);
  // Unix-epoch times keep about 0.2 µs in a double.
  EXPECT_NEAR(static_cast<double>(toNanoseconds(e.image.t) - 1403636579763555584), 0.0, 300.0);

  ASSERT_EQ(reader.groundTruth().size(), 2u);
  const NavState& g = reader.groundTruth()[0];
  EXPECT_EQ(g.p_WI, Eigen::Vector3d(4.688319, -1.786938, 0.783338));
  EXPECT_NEAR(g.q_WI.norm(), 1.0, 1e-15);  // six printed digits: renormalized
  EXPECT_NEAR(g.q_WI.w(), 0.534108, 1e-6);
  EXPECT_NEAR(g.q_WI.z(), -0.082152, 1e-6);
  EXPECT_EQ(g.v_WI, Eigen::Vector3d::Zero());
  EXPECT_EQ(g.b_g, Eigen::Vector3d::Zero());
  EXPECT_EQ(g.b_a, Eigen::Vector3d::Zero());
}

TEST_F(EurocStyleDataset, DefaultsFillWhatTheFilesDoNotGive) {
  SensorOptions defaults;
  defaults.gravity_W = Eigen::Vector3d(0, 0, -9.81);
  defaults.camera.pixel_noise_sigma = 1.5;
  DatasetReader reader(root_, defaults);
  EXPECT_EQ(reader.sensors().gravity_W, Eigen::Vector3d(0, 0, -9.81));
  EXPECT_EQ(reader.sensors().camera.pixel_noise_sigma, 1.5);
  EXPECT_EQ(reader.sensors().camera.fx, 458.654);
}

TEST_F(EurocStyleDataset, ConvertsAColourImageToGrey) {
  const fs::path file = fs::path(root_) / "mav0/cam0/data/1403636579763555584.png";
  ASSERT_TRUE(cv::imwrite(file.string(), cv::Mat(480, 752, CV_8UC3, cv::Scalar(10, 20, 30))));
  DatasetReader reader(root_);
  DatasetEvent e;
  do ASSERT_TRUE(reader.next(&e));
  while (e.kind != DatasetEvent::Kind::kImage);
  ASSERT_EQ(e.image.image.type(), CV_8UC1);
  // OpenCV's BGR → grey weights: 0.114 B + 0.587 G + 0.299 R.
  EXPECT_NEAR(e.image.image.at<uint8_t>(0, 0), 0.114 * 10 + 0.587 * 20 + 0.299 * 30, 1.0);
}

TEST_F(EurocStyleDataset, RejectsASixteenBitImage) {
  const fs::path file = fs::path(root_) / "mav0/cam0/data/1403636579763555584.png";
  ASSERT_TRUE(cv::imwrite(file.string(), cv::Mat(480, 752, CV_16UC1, cv::Scalar(1000))));
  DatasetReader reader(root_);
  DatasetEvent e;
  EXPECT_SIRVIO_ERROR(while (reader.next(&e)){}, "cam0/data.csv:2", "not 8-bit");
}

TEST_F(EurocStyleDataset, NonIdentityImuExtrinsicsCompose) {
  // T_IC = T_BI⁻¹ T_BC and T_CL = T_IC⁻¹ T_BI⁻¹ T_BL: check them on points.
  std::mt19937_64 rng(3);
  const Eigen::Isometry3d T_BI = randomPose(rng), T_BC = randomPose(rng), T_BL = randomPose(rng);
  auto block = [](const Eigen::Isometry3d& T) {
    std::string s = "T_BS:\n  cols: 4\n  rows: 4\n  data: [";
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        std::ostringstream v;
        v.precision(17);
        v << T.matrix()(r, c);
        s += v.str() + (r == 3 && c == 3 ? "]\n" : ", ");
      }
    return s;
  };
  const fs::path mav0 = fs::path(root_) / "mav0";
  test::writeFile(mav0 / "imu0/sensor.yaml", "sensor_type: imu\n" + block(T_BI));
  test::writeFile(mav0 / "cam0/sensor.yaml",
                  "sensor_type: camera\nresolution: [752, 480]\n" + block(T_BC));
  test::writeFile(mav0 / "lrf0/sensor.yaml", "sensor_type: lrf\n" + block(T_BL));
  test::writeFile(mav0 / "lrf0/data.csv", "#timestamp [ns],range [m]\n1403636579763555584,12.5\n");
  DatasetReader reader(root_);
  ASSERT_TRUE(reader.hasRange());
  const Eigen::Isometry3d& T_IC = reader.sensors().camera.T_IC;
  const Eigen::Isometry3d& T_CL = reader.sensors().lrf.T_CL;
  const Eigen::Vector3d p(0.3, -1.2, 4.0);
  EXPECT_LT((T_BI * (T_IC * p) - T_BC * p).norm(), 1e-12);
  EXPECT_LT((T_BI * (T_IC * (T_CL * p)) - T_BL * p).norm(), 1e-12);
  DatasetEvent e;
  size_t ranges = 0;
  while (reader.next(&e)) ranges += e.kind == DatasetEvent::Kind::kRange;
  EXPECT_EQ(ranges, 1u);
}

// Bad input: each case corrupts one file of a valid written dataset.
class BadDataset : public ::testing::Test {
 protected:
  void SetUp() override {
    writeDataset(dir_ / "seq", testSensors());
    mav0_ = dir_.path() / "seq/mav0";
  }
  void expectLoadError(const std::vector<std::string>& needles) {
    EXPECT_TRUE(test::throwsError([&] { DatasetReader reader(dir_ / "seq"); }, needles));
  }
  void expectStreamError(const std::vector<std::string>& needles) {
    DatasetReader reader(dir_ / "seq");
    DatasetEvent e;
    EXPECT_TRUE(test::throwsError([&] { while (reader.next(&e)) {} }, needles));
  }

  TempDir dir_;
  fs::path mav0_;
};

TEST_F(BadDataset, MalformedNumber) {
  test::replaceLine(mav0_ / "imu0/data.csv", 3, "505000000,0.1,abc,0.3,0.4,0.5,0.6");
  expectLoadError({"imu0/data.csv:3", "gyro", "'abc'"});
}

TEST_F(BadDataset, WrongColumnCount) {
  test::replaceLine(mav0_ / "imu0/data.csv", 4, "510000000,0.1,0.2,0.3,0.4,0.5");
  expectLoadError({"imu0/data.csv:4", "expected 7 columns, got 6"});
}

TEST_F(BadDataset, MalformedTimestamp) {
  test::replaceLine(mav0_ / "lrf0/data.csv", 3, "6.0e8,1000");
  expectLoadError({"lrf0/data.csv:3", "timestamp", "integer"});
}

TEST_F(BadDataset, TimestampGoingBack) {
  test::replaceLine(mav0_ / "imu0/data.csv", 4, "501000000,0.1,0.2,0.3,0.4,0.5,0.6");
  expectLoadError({"imu0/data.csv:4", "back in time"});
}

TEST_F(BadDataset, DuplicateTimestamp) {
  test::replaceLine(mav0_ / "cam0/data.csv", 3, "500000000,500000000.png");
  expectLoadError({"cam0/data.csv:3", "duplicate timestamp 500000000"});
}

TEST_F(BadDataset, NotANumber) {
  test::replaceLine(mav0_ / "imu0/data.csv", 2, "500000000,0.1,0.2,0.3,nan,0.5,0.6");
  expectLoadError({"imu0/data.csv:2", "accel", "finite", "'nan'"});
}

TEST_F(BadDataset, InfiniteRange) {
  test::replaceLine(mav0_ / "lrf0/data.csv", 2, "500000000,inf");
  expectLoadError({"lrf0/data.csv:2", "range", "finite"});
}

TEST_F(BadDataset, NegativeRange) {
  test::replaceLine(mav0_ / "lrf0/data.csv", 2, "500000000,-4");
  expectLoadError({"lrf0/data.csv:2", "positive"});
}

TEST_F(BadDataset, GroundTruthNotAQuaternion) {
  test::replaceLine(mav0_ / "state_groundtruth_estimate0/data.csv", 2,
                    "505000000,1,2,3,0.5,0.5,0.5,0.2,0,0,0,0,0,0,0,0,0");
  expectLoadError({"state_groundtruth_estimate0/data.csv:2", "quaternion norm"});
}

TEST_F(BadDataset, GroundTruthColumnCount) {
  test::replaceLine(mav0_ / "state_groundtruth_estimate0/data.csv", 2, "505000000,1,2,3");
  expectLoadError({"state_groundtruth_estimate0/data.csv:2", "17 columns", "or 8"});
}

// Image names that leave cam0/data/ are refused at load, before any file is opened.
TEST_F(BadDataset, ImageNameWithParentComponent) {
  test::replaceLine(mav0_ / "cam0/data.csv", 3, "600000000,../../imu0/data.csv");
  expectLoadError({"cam0/data.csv:3", "inside cam0/data/", "'..'"});
}

TEST_F(BadDataset, ImageNameWithParentComponentInTheMiddle) {
  test::replaceLine(mav0_ / "cam0/data.csv", 3, "600000000,sub/../../600000000.png");
  expectLoadError({"cam0/data.csv:3", "'..'"});
}

TEST_F(BadDataset, AbsoluteImageName) {
  test::replaceLine(mav0_ / "cam0/data.csv", 3, "600000000,/etc/passwd");
  expectLoadError({"cam0/data.csv:3", "absolute path"});
}

TEST_F(BadDataset, ImageNameWithNulByte) {
  test::replaceLine(mav0_ / "cam0/data.csv", 3, std::string("600000000,6.png") + '\0' + "/../x");
  expectLoadError({"cam0/data.csv:3", "control byte"});
}

TEST_F(BadDataset, EmptyImageName) {
  test::replaceLine(mav0_ / "cam0/data.csv", 3, "600000000,  ");
  expectLoadError({"cam0/data.csv:3", "empty image file name"});
}

// A name with a "." component or a dotted file name stays inside and still reads.
TEST_F(BadDataset, DottedImageNameInsideIsAccepted) {
  fs::rename(mav0_ / "cam0/data/600000000.png", mav0_ / "cam0/data/..600000000.png");
  test::replaceLine(mav0_ / "cam0/data.csv", 3, "600000000,./..600000000.png");
  DatasetReader reader(dir_ / "seq");
  DatasetEvent e;
  size_t images = 0;
  while (reader.next(&e)) images += e.kind == DatasetEvent::Kind::kImage;
  EXPECT_EQ(images, reader.imageCount());
}

TEST_F(BadDataset, MissingImageFile) {
  fs::remove(mav0_ / "cam0/data/600000000.png");
  expectStreamError({"cam0/data.csv:3", "600000000.png", "does not exist"});
}

TEST_F(BadDataset, UnreadableImageFile) {
  test::writeFile(mav0_ / "cam0/data/600000000.png", "this is not a PNG");
  expectStreamError({"cam0/data.csv:3", "cannot read image"});
}

TEST_F(BadDataset, WrongImageSize) {
  ASSERT_TRUE(cv::imwrite((mav0_ / "cam0/data/600000000.png").string(),
                          cv::Mat(24, 32, CV_8UC1, cv::Scalar(0))));
  expectStreamError({"cam0/data.csv:3", "is 32x24", "says 64x48"});
}

TEST_F(BadDataset, MissingRequiredFolder) {
  fs::remove_all(mav0_ / "imu0");
  expectLoadError({"imu0", "required folder is missing"});
}

TEST_F(BadDataset, MissingImageFolder) {
  fs::remove_all(mav0_ / "cam0/data");
  expectLoadError({"cam0/data", "required folder is missing"});
}

TEST_F(BadDataset, MissingMav0) {
  fs::remove_all(mav0_);
  expectLoadError({"seq/mav0", "required folder is missing"});
}

TEST_F(BadDataset, MissingDatasetFolder) {
  EXPECT_SIRVIO_ERROR(DatasetReader(dir_ / "nowhere"), "nowhere", "not found");
}

TEST_F(BadDataset, MissingSensorYaml) {
  fs::remove(mav0_ / "cam0/sensor.yaml");
  expectLoadError({"cam0/sensor.yaml", "missing"});
}

TEST_F(BadDataset, MissingLrfData) {
  fs::remove(mav0_ / "lrf0/data.csv");
  expectLoadError({"lrf0/data.csv", "missing"});
}

TEST_F(BadDataset, UnknownSensorYamlKey) {
  std::vector<std::string> lines = test::readLines(mav0_ / "cam0/sensor.yaml");
  lines.push_back("focal_length: 3");
  test::writeLines(mav0_ / "cam0/sensor.yaml", lines);
  expectLoadError({"cam0/sensor.yaml:" + std::to_string(lines.size()),
                   "unknown key 'cam0.focal_length'"});
}

TEST_F(BadDataset, MistypedSensorYamlValue) {
  std::vector<std::string> lines = test::readLines(mav0_ / "lrf0/sensor.yaml");
  int line = 0;
  for (size_t i = 0; i < lines.size(); ++i)
    if (lines[i].rfind("sigma:", 0) == 0) {
      lines[i] = "sigma: abc";
      line = static_cast<int>(i) + 1;
    }
  ASSERT_GT(line, 0);
  test::writeLines(mav0_ / "lrf0/sensor.yaml", lines);
  expectLoadError({"lrf0/sensor.yaml:" + std::to_string(line), "lrf0.sigma", "'abc'"});
}

TEST_F(BadDataset, NegativeNoiseDensity) {
  std::vector<std::string> lines = test::readLines(mav0_ / "imu0/sensor.yaml");
  int line = 0;
  for (size_t i = 0; i < lines.size(); ++i)
    if (lines[i].rfind("accelerometer_random_walk:", 0) == 0) {
      lines[i] = "accelerometer_random_walk: -0.003";
      line = static_cast<int>(i) + 1;
    }
  ASSERT_GT(line, 0);
  test::writeLines(mav0_ / "imu0/sensor.yaml", lines);
  expectLoadError({"imu0/sensor.yaml:" + std::to_string(line),
                   "imu0.accelerometer_random_walk", "must be >= 0"});
}

TEST_F(BadDataset, DuplicateSensorYamlKey) {
  std::vector<std::string> lines = test::readLines(mav0_ / "imu0/sensor.yaml");
  lines.push_back("gyroscope_noise_density: -1");
  test::writeLines(mav0_ / "imu0/sensor.yaml", lines);
  expectLoadError({"imu0/sensor.yaml:" + std::to_string(lines.size()),
                   "duplicate key 'imu0.gyroscope_noise_density'"});
}

TEST_F(BadDataset, TransformThatIsNoRotation) {
  std::string text = test::readFile(mav0_ / "cam0/sensor.yaml");
  const size_t at = text.find("data: [") + 7;
  text.insert(at, "2");  // scales the first entry: no longer orthonormal
  test::writeFile(mav0_ / "cam0/sensor.yaml", text);
  expectLoadError({"cam0/sensor.yaml:", "cam0.T_BS.data", "not a rotation"});
}

TEST_F(BadDataset, WrongDistortionCount) {
  std::vector<std::string> lines = test::readLines(mav0_ / "cam0/sensor.yaml");
  for (auto& line : lines)
    if (line.rfind("distortion_coefficients:", 0) == 0)
      line = "distortion_coefficients: [0.1, 0.2, 0.3]";
  test::writeLines(mav0_ / "cam0/sensor.yaml", lines);
  expectLoadError({"cam0.distortion_coefficients", "expected 4 numbers, got 3"});
}

TEST_F(BadDataset, UnsupportedCameraModel) {
  std::vector<std::string> lines = test::readLines(mav0_ / "cam0/sensor.yaml");
  for (auto& line : lines)
    if (line.rfind("camera_model:", 0) == 0) line = "camera_model: omni";
  test::writeLines(mav0_ / "cam0/sensor.yaml", lines);
  expectLoadError({"cam0.camera_model", "must be one of: pinhole"});
}

TEST_F(BadDataset, YamlSyntaxError) {
  test::writeFile(mav0_ / "imu0/sensor.yaml", "rate_hz: [200\n");
  expectLoadError({"imu0/sensor.yaml:", "YAML syntax error"});
}

// Found by fuzzing (docs/reliability.md).
TEST_F(BadDataset, StampsThatAreOneTimeInSeconds) {
  test::writeLines(mav0_ / "imu0/data.csv", {"1400000000000000000,0,0,0,0,0,9.8",
                                             "1400000000000000100,0,0,0,0,0,9.8"});
  expectLoadError({"imu0/data.csv:2", "same time in seconds"});
}

TEST_F(BadDataset, FocalLengthWithNoFieldOfView) {
  std::vector<std::string> lines = test::readLines(mav0_ / "cam0/sensor.yaml");
  for (auto& line : lines)
    if (line.rfind("intrinsics:", 0) == 0) line = "intrinsics: [1e-300, 1e-300, 1, 1]";
  test::writeLines(mav0_ / "cam0/sensor.yaml", lines);
  expectLoadError({"cam0/sensor.yaml:", "cam0.intrinsics", "field of view"});
}

}  // namespace
}  // namespace sirvio

#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/sensor_options.h"
#include "core/time.h"
#include "core/types.h"

// Datasets in the EuRoC/ASL layout plus an LRF folder (docs/architecture.md, "Dataset layout"):
//
//   SEQ/mav0/imu0/data.csv            #timestamp [ns],w_x,w_y,w_z [rad/s],a_x,a_y,a_z [m/s^2]
//   SEQ/mav0/imu0/sensor.yaml         noise densities and random walks
//   SEQ/mav0/cam0/data.csv            #timestamp [ns],filename
//   SEQ/mav0/cam0/data/<t_ns>.png     8-bit grey images
//   SEQ/mav0/cam0/sensor.yaml         intrinsics, distortion, resolution, T_BS
//   SEQ/mav0/lrf0/data.csv            #timestamp [ns],range [m]        (optional)
//   SEQ/mav0/lrf0/sensor.yaml         sigma, min/max range, T_BS       (optional)
//   SEQ/mav0/state_groundtruth_estimate0/data.csv                      (optional)
//       #timestamp,p_x,p_y,p_z,q_w,q_x,q_y,q_z,v_x,v_y,v_z,b_w_x,b_w_y,b_w_z,b_a_x,b_a_y,b_a_z
//
// Times are int64 nanoseconds in files and seconds inside, converted by core/time.h.
namespace sirvio {

// One measurement of a dataset, in time order.
struct DatasetEvent {
  enum class Kind { kImu, kImage, kRange };
  Kind kind = Kind::kImu;
  ImuSample imu;      // when kind == kImu
  ImageFrame image;   // when kind == kImage; loaded from disk only when the event is read
  RangeSample range;  // when kind == kRange
};

// Streams a dataset: the CSV indices are read (and checked) up front, the images one by one
// as next() reaches them, so a sequence of any length never sits in memory. A real EuRoC
// sequence (no lrf0/, ground truth without the LRF) loads too.
class DatasetReader {
 public:
  // `root` is SEQ (holding mav0/) or SEQ/mav0 itself.
  explicit DatasetReader(const std::string& root);
  // As above, with `defaults` (e.g. the config's sensors section) for every field the
  // sensor.yaml files do not give; a real EuRoC sequence has no gravity_W, for one.
  DatasetReader(const std::string& root, const SensorOptions& defaults);
  ~DatasetReader();
  DatasetReader(DatasetReader&&) noexcept;
  DatasetReader& operator=(DatasetReader&&) noexcept;

  // Sensors from the sensor.yaml files (camera intrinsics, T_IC from cam0's T_BS, IMU noise,
  // LRF sigma, limits and T_CL from lrf0's T_BS); fields a file does not give keep defaults.
  const SensorOptions& sensors() const;
  bool hasRange() const;
  bool hasGroundTruth() const;
  const std::vector<NavState>& groundTruth() const;  // empty without ground truth

  size_t imuCount() const;
  size_t imageCount() const;
  size_t rangeCount() const;

  // The next event in time order (on equal times: IMU, then range, then image, so that an
  // image's LRF reading is known when the image arrives); false at the end. Throws Error for
  // a missing or unreadable image or one of the wrong size. A 3- or 4-channel 8-bit image is
  // converted to grey; any other pixel type is an Error.
  bool next(DatasetEvent* event);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes a dataset. Refuses to write into an existing folder unless `overwrite` is true,
// so no result is lost by accident. Measurements must come in time order per stream.
class DatasetWriter {
 public:
  DatasetWriter(const std::string& root, const SensorOptions& sensors, bool overwrite);
  ~DatasetWriter();  // flushes; close() reports errors, the destructor cannot

  void addImu(const ImuSample& sample);
  void addImage(const ImageFrame& frame);
  void addRange(const RangeSample& sample);
  void addGroundTruth(const NavState& state);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sirvio

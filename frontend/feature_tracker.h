#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "core/pinhole_camera.h"
#include "core/sensor_options.h"
#include "core/types.h"
#include "frontend/frontend_options.h"
#include "frontend/grid_fast_detector.h"
#include "frontend/klt_tracker.h"
#include "core/lrf_beam.h"
#include "frontend/outlier_rejector.h"
#include "frontend/range_feature_selector.h"
#include "frontend/score_series.h"
#include "frontend/template_aligner.h"

// The shared front-end: images (and the LRF reading at each) in, FrameTracks out.
//
// Per image: KLT-track the previous image's points (forward-backward checked, optionally
// started from the IMU-rotation prediction), drop RANSAC outliers, score the LRF pixel,
// create a range feature when the selector fires (N frames late, from buffered pyramids),
// re-align tracks that are due to their detection patch (drift correction, TemplateAligner),
// and refill the grid with FAST corners. The FrameTracks contract is in docs/frontend.md.
namespace sirvio {

// A range feature's history from its creation frame to the frame where it entered the tracks.
struct RangeFeatureRecord {
  uint64_t track_id = 0;
  double t_created = 0.0;     // time of the frame whose LRF reading it carries
  double range = 0.0;         // that reading, metres along the beam
  std::vector<double> times;  // t_created, ..., the frame it entered
  std::vector<Eigen::Vector2d> pixels;  // its pixel in each of those frames
};

class FeatureTracker {
 public:
  // Camera model and LRF mounting come from sensors (camera, lrf.T_CL).
  FeatureTracker(const FrontendOptions& options, const SensorOptions& sensors);

  // One image, in increasing time. `range` is the LRF reading at this image, if any.
  // R_prev_curr, when given, rotates current-camera vectors into the previous camera frame
  // (from the gyro); it seeds KLT and turns RANSAC into rotation-compensated 2-point RANSAC.
  // Throws Error for an empty, non-grey or wrong-size image, a time that does not increase,
  // or a non-finite or non-positive range.
  FrameTracks track(const ImageFrame& frame, const std::optional<RangeSample>& range,
                    const std::optional<Eigen::Quaterniond>& R_prev_curr = {});

  // Pixel (distorted, in the image) of each observation of the last FrameTracks, same order.
  const std::vector<Eigen::Vector2d>& lastPixels() const { return last_pixels_; }
  // The score series so far, one sample per image (paper Fig. 7).
  const std::vector<ScoreSample>& scores() const { return scores_; }
  const std::vector<RangeFeatureRecord>& rangeFeatures() const { return range_features_; }

  // Template alignments so far, the tracks they dropped (ECC failed, low correlation, too
  // large a shift) and the tracks retired for their scale (drift correction).
  size_t alignments() const { return alignments_; }
  size_t alignmentDrops() const { return alignment_drops_; }
  size_t scaleRetirements() const { return scale_retirements_; }

  const FrontendOptions& options() const { return options_; }
  const PinholeCamera& camera() const { return camera_; }
  const LrfBeam& beam() const { return beam_; }

 private:
  struct Track {
    uint64_t id;
    cv::Point2f px;
    Eigen::Vector2d xy;  // normalized undistorted
    int length;
    bool is_range_feature;
    double range;
    TrackTemplate tmpl;  // empty patch when drift correction is off
  };
  struct BufferedFrame {
    double t;
    std::shared_ptr<const ImagePyramid> pyramid;
    std::optional<RangeSample> range;
    std::optional<Eigen::Vector2d> lrf_px;
  };

  void checkInput(const ImageFrame& frame, const std::optional<RangeSample>& range) const;
  void trackExisting(const ImagePyramid& prev, const ImagePyramid& curr,
                     const std::optional<Eigen::Quaterniond>& R_prev_curr);
  void correctDrift(const cv::Mat& image, const std::vector<cv::Point2f>& px_prev);
  void createRangeFeature(size_t frame_index);
  void detectNew(const cv::Mat& image);
  Eigen::Vector2d normalized(const cv::Point2f& px) const;

  FrontendOptions options_;
  PinholeCamera camera_;
  LrfBeam beam_;
  GridFastDetector detector_;
  KltTracker klt_;
  OutlierRejector rejector_;
  RangeFeatureSelector selector_;
  TemplateAligner aligner_;

  std::deque<BufferedFrame> buffer_;  // the last lookahead + 1 images
  std::vector<Track> tracks_;
  uint64_t next_id_ = 0;
  std::vector<ScoreSample> scores_;
  std::vector<RangeFeatureRecord> range_features_;
  std::vector<Eigen::Vector2d> last_pixels_;
  size_t alignments_ = 0, alignment_drops_ = 0, scale_retirements_ = 0;
};

}  // namespace sirvio

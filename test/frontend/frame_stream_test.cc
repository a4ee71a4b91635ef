#include "frontend/frame_stream.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/time.h"

namespace sirvio {
namespace {

// A MeasurementSource over a fixed list of events.
class ListSource : public MeasurementSource {
 public:
  explicit ListSource(std::vector<MeasurementEvent> events, bool tracks = false)
      : events_(std::move(events)), tracks_(tracks) {}
  bool next(MeasurementEvent* e) override {
    if (i_ == events_.size()) return false;
    *e = events_[i_++];
    return true;
  }
  bool yieldsTracks() const override { return tracks_; }
  size_t frameCount() const override { return 0; }

 private:
  std::vector<MeasurementEvent> events_;
  bool tracks_;
  size_t i_ = 0;
};

MeasurementEvent imu(int64_t ns, double wz) {
  MeasurementEvent e;
  e.kind = MeasurementEvent::Kind::kImu;
  e.imu.t = toSeconds(ns);
  e.imu.gyro = Eigen::Vector3d(0, 0, wz);
  return e;
}
MeasurementEvent range(int64_t ns, double r) {
  MeasurementEvent e;
  e.kind = MeasurementEvent::Kind::kRange;
  e.range = {toSeconds(ns), r};
  return e;
}
MeasurementEvent image(int64_t ns) {
  MeasurementEvent e;
  e.kind = MeasurementEvent::Kind::kImage;
  e.image.t = toSeconds(ns);
  e.image.image = cv::Mat(4, 4, CV_8UC1, cv::Scalar(0));
  return e;
}

// IMU at 200 Hz over [0, 0.3] s turning at 1 rad/s about I's z; images at 0.1 and 0.2 s; an
// LRF reading 2 ms after the first image (inside the 5 ms tolerance) and 7 ms after the
// second (outside).
std::vector<MeasurementEvent> scene() {
  std::vector<MeasurementEvent> events;
  for (int64_t ns = 0; ns <= 300000000; ns += 5000000) {
    events.push_back(imu(ns, 1.0));
    if (ns == 100000000 || ns == 200000000) events.push_back(image(ns));
    if (ns == 100000000) events.push_back(range(102000000, 420.0));
    if (ns == 205000000) events.push_back(range(207000000, 430.0));
  }
  return events;
}

TEST(FrameStream, PairsEachImageWithItsLrfReadingAndKeepsTimeOrder) {
  ListSource source(scene());
  FrameStream stream(source, SensorOptions{}, 0.005);
  std::vector<StreamEvent> out;
  StreamEvent e;
  while (stream.next(&e)) out.push_back(e);

  ASSERT_EQ(out.size(), 61u + 2u);
  double last_t = -1.0;
  std::vector<StreamFrame> frames;
  for (size_t i = 0; i < out.size(); ++i) {
    const StreamEvent& x = out[i];
    const double t = x.kind == StreamEvent::Kind::kImu ? x.imu.t : x.frame.t;
    EXPECT_GE(t, last_t);
    last_t = t;
    if (x.kind != StreamEvent::Kind::kFrame) continue;
    frames.push_back(x.frame);
    // The IMU sample at the frame's own time comes before it, the next one (read while the
    // image waited for its LRF reading) after it.
    ASSERT_EQ(out[i - 1].kind, StreamEvent::Kind::kImu);
    EXPECT_EQ(out[i - 1].imu.t, t);
    ASSERT_EQ(out[i + 1].kind, StreamEvent::Kind::kImu);
    EXPECT_GT(out[i + 1].imu.t, t);
  }
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].index, 0u);
  EXPECT_EQ(frames[1].index, 1u);
  EXPECT_TRUE(frames[0].has_image);
  ASSERT_TRUE(frames[0].range);
  EXPECT_EQ(frames[0].range->range, 420.0);
  EXPECT_FALSE(frames[1].range);  // 7 ms away: no reading for this image
  EXPECT_FALSE(frames[0].R_prev_curr);
  ASSERT_TRUE(frames[1].R_prev_curr);
  // 0.1 s at 1 rad/s about I's z, seen in C: the angle is 0.1 rad whatever R_IC is.
  EXPECT_NEAR(Eigen::AngleAxisd(*frames[1].R_prev_curr).angle(), 0.1, 1e-12);
}

TEST(FrameStream, PassesFrameTracksThroughWithTheirReading) {
  std::vector<MeasurementEvent> events = {imu(0, 0.0), imu(5000000, 0.0)};
  MeasurementEvent tracks;
  tracks.kind = MeasurementEvent::Kind::kTracks;
  tracks.tracks.t = toSeconds(5000000);
  tracks.tracks.obs.resize(3);
  tracks.tracks.range = RangeSample{tracks.tracks.t, 300.0};
  events.push_back(tracks);
  events.push_back(imu(10000000, 0.0));
  ListSource source(events, true);
  FrameStream stream(source, SensorOptions{});
  StreamEvent e;
  std::vector<StreamEvent::Kind> kinds;
  while (stream.next(&e)) {
    kinds.push_back(e.kind);
    if (e.kind == StreamEvent::Kind::kFrame) {
      EXPECT_FALSE(e.frame.has_image);
      EXPECT_EQ(e.frame.tracks.obs.size(), 3u);
      ASSERT_TRUE(e.frame.range);
      EXPECT_EQ(e.frame.range->range, 300.0);
    }
  }
  using K = StreamEvent::Kind;
  EXPECT_EQ(kinds, (std::vector<K>{K::kImu, K::kImu, K::kFrame, K::kImu}));
}

}  // namespace
}  // namespace sirvio

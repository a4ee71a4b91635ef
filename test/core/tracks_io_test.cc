#include "core/tracks_io.h"

#include <gtest/gtest.h>

#include <random>

#include "core/dataset.h"
#include "test/core/test_files.h"

namespace sirvio {
namespace {

using test::TempDir;

std::vector<FrameTracks> randomFrames() {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, 0.3);
  std::vector<FrameTracks> frames;
  for (int k = 0; k < 12; ++k) {
    FrameTracks f;
    f.t = 0.1 * k;
    if (k % 3 != 2) f.range = RangeSample{f.t, 12000.0 - 56.0 * f.t + n(rng)};
    // Frame 4 has no observations (all tracks lost), frame 5 neither and no LRF reading.
    const int count = (k == 4 || k == 5) ? 0 : 3 + k % 4;
    for (int i = 0; i < count; ++i) {
      Observation o;
      o.track_id = (k < 4 ? 0 : 100) + i + (i == 2 ? (uint64_t{1} << 62) : 0);
      o.uv = Eigen::Vector2d(n(rng), n(rng));
      o.is_range_feature = i == 1 && f.range.has_value();
      o.range = o.is_range_feature ? f.range->range : 0.0;
      o.track_length = 1 + k;
      f.obs.push_back(o);
    }
    frames.push_back(f);
  }
  frames[5].range.reset();
  return frames;
}

void writeFrames(const std::string& path, const std::vector<FrameTracks>& frames) {
  FrameTracksWriter writer(path, false);
  for (const auto& f : frames) writer.write(f);
  writer.close();
}

TEST(FrameTracksFile, WriteReadRoundTripIsExact) {
  TempDir dir;
  const std::vector<FrameTracks> frames = randomFrames();
  writeFrames(dir / "tracks.csv", frames);
  const std::vector<FrameTracks> back = readFrameTracks(dir / "tracks.csv");
  ASSERT_EQ(back.size(), frames.size());
  for (size_t k = 0; k < frames.size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(toNanoseconds(back[k].t), toNanoseconds(frames[k].t));
    ASSERT_EQ(back[k].range.has_value(), frames[k].range.has_value());
    if (frames[k].range) {
      EXPECT_EQ(back[k].range->range, frames[k].range->range);
      EXPECT_EQ(back[k].range->t, back[k].t);
    }
    ASSERT_EQ(back[k].obs.size(), frames[k].obs.size());
    for (size_t i = 0; i < frames[k].obs.size(); ++i) {
      const Observation& a = back[k].obs[i];
      const Observation& b = frames[k].obs[i];
      EXPECT_EQ(a.track_id, b.track_id);
      EXPECT_EQ(a.uv, b.uv);
      EXPECT_EQ(a.is_range_feature, b.is_range_feature);
      EXPECT_EQ(a.range, b.range);
      EXPECT_EQ(a.track_length, b.track_length);
    }
  }
}

TEST(FrameTracksFile, FormatIsTheDocumentedOne) {
  TempDir dir;
  FrameTracks f;
  f.t = 1.5;
  f.range = RangeSample{1.5, 812.25};
  Observation o;
  o.track_id = 7;
  o.uv = Eigen::Vector2d(0.5, -0.25);
  o.is_range_feature = true;
  o.range = 812.25;
  o.track_length = 3;
  f.obs.push_back(o);
  FrameTracks empty;
  empty.t = 1.6;
  {
    FrameTracksWriter writer(dir / "t.csv", false);
    writer.write(f);
    writer.write(empty);
    writer.close();
  }
  EXPECT_EQ(test::readFile(dir / "t.csv"),
            "#timestamp [ns],track_id,u,v,is_range_feature,range [m],track_length,lrf_range [m]\n"
            "1500000000,7,0.5,-0.25,1,812.25,3,812.25\n"
            "1600000000,,,,,,,\n");
}

TEST(FrameTracksFile, WriterRefusesBadFrames) {
  TempDir dir;
  test::writeFile(dir / "old.csv", "x");
  EXPECT_SIRVIO_ERROR(FrameTracksWriter(dir / "old.csv", false), "old.csv", "exists");
  FrameTracksWriter writer(dir / "t.csv", false);
  FrameTracks f;
  f.t = 1.0;
  writer.write(f);
  EXPECT_SIRVIO_ERROR(writer.write(f), "t.csv", "not after");
  f.t = 2.0;
  f.obs.resize(2);
  EXPECT_SIRVIO_ERROR(writer.write(f), "duplicate track id");
  f.obs[1].track_id = 1;
  f.obs[1].uv.x() = NAN;
  EXPECT_SIRVIO_ERROR(writer.write(f), "not finite");
  f.obs[1].uv.x() = 0.0;
  f.obs[1].track_length = 0;
  EXPECT_SIRVIO_ERROR(writer.write(f), "track_length");
  f.obs[1].track_length = 1;
  f.range = RangeSample{2.0, -1.0};
  EXPECT_SIRVIO_ERROR(writer.write(f), "LRF range");
  f.range.reset();
  writer.write(f);  // the refused attempts left no trace
  writer.close();
  EXPECT_EQ(readFrameTracks(dir / "t.csv").size(), 2u);
}

class BadTracksFile : public ::testing::Test {
 protected:
  void SetUp() override {
    writeFrames(path_, randomFrames());
    lines_ = test::readLines(path_);
  }
  void expectError(const std::vector<std::string>& needles) {
    test::writeLines(path_, lines_);
    EXPECT_TRUE(test::throwsError([&] { readFrameTracks(path_); }, needles));
  }
  TempDir dir_;
  std::string path_ = dir_ / "tracks.csv";
  std::vector<std::string> lines_;
};

// Rows 2..4 are frame 0 (t = 0, three observations, with an LRF reading).
TEST_F(BadTracksFile, WrongColumnCount) {
  lines_[2] = "0,1,0.1,0.2,0,0,1";
  expectError({"tracks.csv:3", "expected 8 columns, got 7"});
}

// Found by fuzzing (docs/reliability.md).
TEST_F(BadTracksFile, StampsThatAreOneTimeInSeconds) {
  lines_ = {lines_[0], "1000000000000000000,1,0.1,0.2,0,0,1,",
            "1000000000000000001,1,0.1,0.2,0,0,1,"};
  expectError({"tracks.csv:3", "same time in seconds"});
  lines_ = {lines_[0], "9223372036854775807,1,0.1,0.2,0,0,1,"};
  expectError({"tracks.csv:2", "beyond +-2^62 ns"});
}

TEST_F(BadTracksFile, MalformedNumber) {
  lines_[1] = "0,0,0.1,zz,0,0,1,";
  expectError({"tracks.csv:2", "v:", "'zz'"});
}

TEST_F(BadTracksFile, NotANumber) {
  lines_[1] = "0,0,nan,0.2,0,0,1,";
  expectError({"tracks.csv:2", "u:", "finite"});
}

TEST_F(BadTracksFile, TimeGoingBack) {
  lines_[5] = "-5" + lines_[5].substr(lines_[5].find(','));
  expectError({"tracks.csv:6", "goes back in time"});
}

TEST_F(BadTracksFile, DuplicateTrackInAFrame) {
  lines_[2] = lines_[1];
  expectError({"tracks.csv:3", "duplicate track_id 0"});
}

TEST_F(BadTracksFile, BadRangeFlag) {
  lines_[1] = "0,0,0.1,0.2,2,0,1," + lines_[1].substr(lines_[1].rfind(',') + 1);
  expectError({"tracks.csv:2", "is_range_feature must be 0 or 1"});
}

TEST_F(BadTracksFile, LrfReadingDiffersWithinAFrame) {
  lines_[2] = lines_[2].substr(0, lines_[2].rfind(',') + 1) + "17";
  expectError({"tracks.csv:3", "lrf_range differs"});
}

TEST_F(BadTracksFile, NegativeTrackId) {
  lines_[1] = "0,-1,0.1,0.2,0,0,1," + lines_[1].substr(lines_[1].rfind(',') + 1);
  expectError({"tracks.csv:2", "track_id", "non-negative integer"});
}

TEST_F(BadTracksFile, EmptyFrameRowWithData) {
  lines_[1] = "0,,0.1,,,,,";
  expectError({"tracks.csv:2", "without track_id"});
}

TEST_F(BadTracksFile, NonPositiveTrackLength) {
  lines_[1] = "0,0,0.1,0.2,0,0,0," + lines_[1].substr(lines_[1].rfind(',') + 1);
  expectError({"tracks.csv:2", "track_length must be a positive integer"});
}

}  // namespace
}  // namespace sirvio

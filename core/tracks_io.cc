#include "core/tracks_io.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <unordered_set>

#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"

namespace sirvio {
namespace {

const char* const kHeader =
    "#timestamp [ns],track_id,u,v,is_range_feature,range [m],track_length,lrf_range [m]";

}  // namespace

FrameTracksWriter::FrameTracksWriter(const std::string& path, bool overwrite) : path_(path) {
  csv::openOutput(path, overwrite, out_);
  out_ << kHeader << '\n';
}

void FrameTracksWriter::write(const FrameTracks& frame) {
  if (!std::isfinite(frame.t)) throw Error(path_, 0, "frame time is not finite");
  const int64_t ns = toNanoseconds(frame.t);
  if (has_last_ && ns <= toNanoseconds(last_t_))
    throw Error(path_, 0,
                "frame at t = " + csv::formatDouble(frame.t) + " is not after the previous " +
                    csv::formatDouble(last_t_));
  std::string lrf;
  if (frame.range) {
    if (!(std::isfinite(frame.range->range) && frame.range->range > 0.0))
      throw Error(path_, 0, "LRF range of the frame at t = " + csv::formatDouble(frame.t) +
                                " must be positive and finite");
    lrf = csv::formatDouble(frame.range->range);
  }
  std::unordered_set<uint64_t> ids;
  for (const Observation& o : frame.obs) {
    const std::string at = " (frame t = " + csv::formatDouble(frame.t) +
                           ", track " + std::to_string(o.track_id) + ")";
    if (!o.uv.allFinite() || !std::isfinite(o.range) || o.range < 0.0)
      throw Error(path_, 0, "observation is not finite or has a negative range" + at);
    if (o.track_length < 1) throw Error(path_, 0, "track_length must be >= 1" + at);
    if (!ids.insert(o.track_id).second) throw Error(path_, 0, "duplicate track id" + at);
  }
  has_last_ = true;
  last_t_ = frame.t;
  if (frame.obs.empty()) {
    out_ << ns << ",,,,,,," << lrf << '\n';
    return;
  }
  for (const Observation& o : frame.obs) {
    out_ << ns << ',' << o.track_id << ',' << csv::formatDouble(o.uv.x()) << ','
         << csv::formatDouble(o.uv.y()) << ',' << (o.is_range_feature ? 1 : 0) << ','
         << csv::formatDouble(o.range) << ',' << o.track_length << ',' << lrf << '\n';
  }
}

void FrameTracksWriter::close() { csv::closeOutput(path_, out_); }

std::vector<FrameTracks> readFrameTracks(const std::string& path) {
  csv::Reader in(path);
  std::vector<FrameTracks> frames;
  int64_t last_ns = 0;
  bool last_is_empty = false;
  std::unordered_set<uint64_t> ids;  // of the frame being read
  while (in.next()) {
    in.expectColumns(8);
    const int64_t ns = in.timestampAt(0);
    std::optional<double> lrf;
    if (!in.field(7).empty()) {
      lrf = in.doubleAt(7, "lrf_range");
      if (!(*lrf > 0.0)) in.fail("lrf_range must be positive, got " + std::string(in.field(7)));
    }
    const bool empty_row = in.field(1).empty();
    if (frames.empty() || ns > last_ns) {
      if (!frames.empty()) in.expectAfter(ns, last_ns);
      FrameTracks f;
      f.t = toSeconds(ns);
      if (lrf) f.range = RangeSample{f.t, *lrf};
      frames.push_back(std::move(f));
      ids.clear();
    } else if (ns < last_ns) {
      in.fail("timestamp " + std::to_string(ns) + " goes back in time (previous " +
              std::to_string(last_ns) + ")");
    } else {
      if (empty_row || last_is_empty)
        in.fail("a frame without observations must be a single row");
      const std::optional<RangeSample>& frame_lrf = frames.back().range;
      if (lrf.has_value() != frame_lrf.has_value() || (lrf && *lrf != frame_lrf->range))
        in.fail("lrf_range differs from the frame's earlier rows");
    }
    last_ns = ns;
    last_is_empty = empty_row;
    if (empty_row) {
      for (size_t i = 2; i < 7; ++i)
        if (!in.field(i).empty()) in.fail("a row without track_id must have no observation");
      continue;
    }
    Observation o;
    o.track_id = in.uint64At(1, "track_id");
    o.uv = Eigen::Vector2d(in.doubleAt(2, "u"), in.doubleAt(3, "v"));
    const std::string_view flag = in.field(4);
    if (flag != "0" && flag != "1")
      in.fail("is_range_feature must be 0 or 1, got '" + std::string(flag) + "'");
    o.is_range_feature = flag == "1";
    o.range = in.doubleAt(5, "range");
    if (o.range < 0.0) in.fail("range must not be negative");
    const int64_t length = in.int64At(6, "track_length");
    if (length < 1 || length > std::numeric_limits<int>::max())
      in.fail("track_length must be a positive integer");
    o.track_length = static_cast<int>(length);
    if (!ids.insert(o.track_id).second)
      in.fail("duplicate track_id " + std::to_string(o.track_id) + " in one frame");
    frames.back().obs.push_back(o);
  }
  return frames;
}

}  // namespace sirvio

// readFrameTracks (core/tracks_io.h). Invariants: frame times finite and strictly
// increasing; per frame unique track ids, finite uv, finite non-negative range, track_length
// >= 1; the frame's LRF reading positive, finite and at the frame's time. What reads is
// written back with FrameTracksWriter and must read back identical.
#include <cmath>
#include <filesystem>
#include <unordered_set>

#include "core/tracks_io.h"
#include "test/fuzz/fuzz_support.h"

using namespace sirvio;

namespace {

bool same(const std::vector<FrameTracks>& a, const std::vector<FrameTracks>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].t != b[i].t || a[i].obs.size() != b[i].obs.size() ||
        a[i].range.has_value() != b[i].range.has_value())
      return false;
    if (a[i].range && (a[i].range->t != b[i].range->t || a[i].range->range != b[i].range->range))
      return false;
    for (size_t k = 0; k < a[i].obs.size(); ++k) {
      const Observation &x = a[i].obs[k], &y = b[i].obs[k];
      if (x.track_id != y.track_id || x.uv != y.uv || x.is_range_feature != y.is_range_feature ||
          x.range != y.range || x.track_length != y.track_length)
        return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fuzz::scratchDir() + "/tracks.csv";
  fuzz::writeFile(path, data, size);
  std::vector<FrameTracks> frames;
  if (!fuzz::readsOrRejects([&] { frames = readFrameTracks(path); }, path)) return 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameTracks& f = frames[i];
    FUZZ_EXPECT(std::isfinite(f.t), "frame time not finite");
    if (i > 0) FUZZ_EXPECT(f.t > frames[i - 1].t, "frame times do not increase");
    if (f.range)
      FUZZ_EXPECT(std::isfinite(f.range->range) && f.range->range > 0.0 && f.range->t == f.t,
                  "bad LRF reading");
    std::unordered_set<uint64_t> ids;
    for (const Observation& o : f.obs) {
      FUZZ_EXPECT(ids.insert(o.track_id).second, "duplicate track id in a frame");
      FUZZ_EXPECT(o.uv.allFinite(), "uv not finite");
      FUZZ_EXPECT(std::isfinite(o.range) && o.range >= 0.0, "range negative or not finite");
      FUZZ_EXPECT(o.track_length >= 1, "track_length < 1");
    }
  }
  const std::string copy = fuzz::scratchDir() + "/tracks_copy.csv";
  const bool rewritten = fuzz::readsOrRejects([&] {
    FrameTracksWriter w(copy, true);
    for (const FrameTracks& f : frames) w.write(f);
    w.close();
  });
  FUZZ_EXPECT(rewritten, "FrameTracksWriter refuses frames readFrameTracks accepted");
  std::vector<FrameTracks> back;
  FUZZ_EXPECT(fuzz::readsOrRejects([&] { back = readFrameTracks(copy); }),
              "a written FrameTracks file does not read");
  FUZZ_EXPECT(same(frames, back), "frames do not read back identical");
  return 0;
}

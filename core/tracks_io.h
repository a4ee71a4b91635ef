#pragma once

#include <fstream>
#include <string>
#include <vector>

#include "core/types.h"

// FrameTracks on disk, so that the front-end (sirvio_track) and the simulator's
// feature-level mode (sirvio_sim --mode features) write the same thing and a back-end can
// run from either. One CSV, one row per observation, frames in time order:
//
//   #timestamp [ns],track_id,u,v,is_range_feature,range [m],track_length,lrf_range [m]
//
// u, v are normalized undistorted coordinates printed with 17 significant digits; lrf_range
// is the frame's LRF reading or empty when it has none. A frame with no observations is one
// row with an empty track_id, so that no frame (and no LRF reading) is lost.
namespace sirvio {

class FrameTracksWriter {
 public:
  // Refuses an existing file unless overwrite is true.
  FrameTracksWriter(const std::string& path, bool overwrite);
  void write(const FrameTracks& frame);  // frames must come in increasing time
  void close();

 private:
  std::string path_;
  std::ofstream out_;
  bool has_last_ = false;
  double last_t_ = 0.0;
};

// Reads the whole file back; Error naming file and line for any malformed row, NaN, or time
// that goes backwards.
std::vector<FrameTracks> readFrameTracks(const std::string& path);

}  // namespace sirvio

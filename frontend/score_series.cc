#include "frontend/score_series.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include "core/dataset.h"
#include "core/error.h"

namespace sirvio {

void writeScoreSeries(const std::string& path, const std::vector<ScoreSample>& series,
                      bool overwrite) {
  if (!overwrite && std::filesystem::exists(path))
    throw Error(path, 0, "exists; pass --overwrite to replace it");
  std::ofstream out(path);
  if (!out) throw Error(path, 0, "cannot open for writing");
  out << "#timestamp [ns],score,lrf_u,lrf_v,has_range,range [m],triggered,created,track_id\n";
  out << std::setprecision(10);
  for (const auto& s : series) {
    out << toNanoseconds(s.t) << ',';
    if (std::isfinite(s.score)) out << s.score;
    out << ',' << s.lrf_px.x() << ',' << s.lrf_px.y() << ',' << (s.has_range ? 1 : 0) << ',';
    if (s.has_range) out << s.range;
    out << ',' << (s.triggered ? 1 : 0) << ',' << (s.created ? 1 : 0) << ',';
    if (s.created) out << s.track_id;
    out << '\n';
  }
  out.flush();
  if (!out) throw Error(path, 0, "write failed");
}

}  // namespace sirvio

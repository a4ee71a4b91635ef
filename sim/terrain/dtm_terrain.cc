#include "sim/terrain/dtm_terrain.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <deque>
#include <filesystem>
#include <mutex>

#include "core/error.h"

namespace sirvio::sim {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// Metres per unit of a band's unit type; 0 when it is no length unit GDAL reports.
double metresPerUnit(const std::string& unit) {
  const std::string u = lower(unit);
  if (u.empty() || u == "m" || u == "metre" || u == "metres" || u == "meter" || u == "meters")
    return 1.0;
  if (u == "km" || u == "kilometre" || u == "kilometer" || u == "kilometers" || u == "kilometres")
    return 1000.0;
  return 0.0;
}

}  // namespace

DtmTerrain::DtmTerrain(int nx, int ny, double x0, double y0, double spacing,
                       std::vector<float> heights, std::vector<unsigned char> valid,
                       std::string path, Eigen::Vector2d offset)
    : Heightfield(nx, ny, x0, y0, spacing, std::move(heights)), valid_(std::move(valid)),
      path_(std::move(path)), offset_(std::move(offset)) {}

bool DtmTerrain::isValid(double x, double y) const {
  const Eigen::AlignedBox2d b = bounds();
  if (!b.contains(Eigen::Vector2d(x, y))) return false;
  const int i = static_cast<int>(std::lround((x - b.min().x()) / spacing()));
  const int j = static_cast<int>(std::lround((y - b.min().y()) / spacing()));
  return valid_[static_cast<size_t>(j) * nx() + i] != 0;
}

std::shared_ptr<const DtmTerrain> DtmTerrain::load(const TerrainOptions& options) {
  const std::string& path = options.dtm_path;
  if (path.empty()) throw Error("", 0, "sim.terrain.dtm_path: empty (type dtm needs a raster file)");
  if (!std::filesystem::is_regular_file(path)) throw Error(path, 0, "DTM file not found");
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });

  CPLErrorReset();
  CPLPushErrorHandler(CPLQuietErrorHandler);
  std::unique_ptr<GDALDataset> ds(
      static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly)));
  CPLPopErrorHandler();
  if (!ds) throw Error(path, 0, std::string("GDAL cannot read the DTM: ") + CPLGetLastErrorMsg());
  if (options.dtm_band > ds->GetRasterCount())
    throw Error(path, 0, "DTM has " + std::to_string(ds->GetRasterCount()) + " band(s), band " +
                             std::to_string(options.dtm_band) + " requested");
  const int w = ds->GetRasterXSize(), h = ds->GetRasterYSize();
  if (w < 2 || h < 2) throw Error(path, 0, "DTM must have at least 2x2 posts");

  double gt[6];
  if (ds->GetGeoTransform(gt) != CE_None)
    throw Error(path, 0, "DTM has no geotransform (post spacing and position unknown)");
  if (gt[2] != 0.0 || gt[4] != 0.0) throw Error(path, 0, "DTM grid is rotated; not supported");
  if (!(std::fabs(gt[1]) > 0.0) ||
      std::fabs(std::fabs(gt[1]) - std::fabs(gt[5])) > 1e-9 * std::fabs(gt[1]))
    throw Error(path, 0, "DTM posts are not square");
  if (const OGRSpatialReference* srs = ds->GetSpatialRef()) {
    if (srs->IsGeographic())
      throw Error(path, 0, "DTM is in geographic (degree) coordinates; reproject it to metres "
                           "(gdalwarp -t_srs with an equirectangular Mars projection)");
    const double linear = srs->GetLinearUnits();
    if (srs->IsProjected() && std::fabs(linear - 1.0) > 1e-9)
      throw Error(path, 0, "DTM projection units are not metres");
  }

  GDALRasterBand* band = ds->GetRasterBand(options.dtm_band);
  const double unit = metresPerUnit(band->GetUnitType());
  if (unit == 0.0)
    throw Error(path, 0, std::string("DTM height unit '") + band->GetUnitType() +
                             "' is not a length unit");
  int has_nodata = 0, has_scale = 0, has_offset = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  double scale = band->GetScale(&has_scale), offset = band->GetOffset(&has_offset);
  if (!has_scale) scale = 1.0;
  if (!has_offset) offset = 0.0;

  std::vector<double> raw(static_cast<size_t>(w) * h);
  if (band->RasterIO(GF_Read, 0, 0, w, h, raw.data(), w, h, GDT_Float64, 0, 0) != CE_None)
    throw Error(path, 0, std::string("GDAL cannot read the DTM pixels: ") + CPLGetLastErrorMsg());

  // Heightfield posts run south to north (y up); a north-up raster's rows run north to south.
  const bool north_up = gt[5] < 0.0;
  const bool east_right = gt[1] > 0.0;
  std::vector<float> heights(raw.size());
  std::vector<unsigned char> valid(raw.size(), 0);
  std::deque<size_t> frontier;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const double v = raw[static_cast<size_t>(r) * w + c];
      const int i = east_right ? c : w - 1 - c;
      const int j = north_up ? h - 1 - r : r;
      const size_t k = static_cast<size_t>(j) * w + i;
      const bool ok = std::isfinite(v) && v > -1e30 && !(has_nodata && v == nodata);
      if (ok) {
        heights[k] = static_cast<float>((v * scale + offset) * unit);
        valid[k] = 1;
        frontier.push_back(k);
      }
    }
  if (frontier.empty()) {
    std::fill(heights.begin(), heights.end(), static_cast<float>(options.dtm_nodata_fill_m));
  } else {
    // Multi-source breadth-first fill: each hole takes the height of its nearest valid post.
    std::vector<unsigned char> done = valid;
    while (!frontier.empty()) {
      const size_t k = frontier.front();
      frontier.pop_front();
      const int i = static_cast<int>(k % w), j = static_cast<int>(k / w);
      const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
      for (int n = 0; n < 4; ++n) {
        const int a = i + di[n], b = j + dj[n];
        if (a < 0 || b < 0 || a >= w || b >= h) continue;
        const size_t q = static_cast<size_t>(b) * w + a;
        if (done[q]) continue;
        done[q] = 1;
        heights[q] = heights[k];
        frontier.push_back(q);
      }
    }
  }

  const double spacing = std::fabs(gt[1]);
  // Projected coordinates of post (0, 0): the centre of the south-west pixel.
  const double west = std::min(gt[0], gt[0] + w * gt[1]);
  const double south = std::min(gt[3], gt[3] + h * gt[5]);
  const Eigen::Vector2d sw_centre(west + 0.5 * spacing, south + 0.5 * spacing);
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  if (options.dtm_center) shift = sw_centre + 0.5 * spacing * Eigen::Vector2d(w - 1, h - 1);
  const Eigen::Vector2d origin = sw_centre - shift;
  return std::make_shared<DtmTerrain>(w, h, origin.x(), origin.y(), spacing, std::move(heights),
                                      std::move(valid), path, shift);
}

}  // namespace sirvio::sim

#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/terrain/heightfield.h"
#include "sim/terrain/terrain_options.h"

namespace sirvio::sim {

// A digital terrain model read through GDAL (GeoTIFF, PDS3 .IMG as HiRISE DTMs, or any
// raster GDAL reads): one band of heights in metres (the band's unit type may say "m",
// "metre(s)", "meter(s)" or "km"; scale and offset are applied), square posts in a projected
// coordinate system. Posts are pixel centres; heights are bilinear between them. Nodata
// posts (the band's nodata value, non-finite values and values below -1e30 as HiRISE's
// -3.4e38) are filled from the nearest valid post and reported by isValid().
class DtmTerrain : public Heightfield {
 public:
  // Throws sirvio::Error naming the file for a missing or unreadable file, a bad band, a
  // rotated or non-square grid, a geographic (degree) grid, or a unit that is not a length.
  static std::shared_ptr<const DtmTerrain> load(const TerrainOptions& options);

  // False where the DTM had no data (within half a post of a nodata post).
  bool isValid(double x, double y) const;
  const std::string& path() const { return path_; }
  // World position of the raster's projected origin: world = projected - offset.
  const Eigen::Vector2d& projectedOffset() const { return offset_; }

  DtmTerrain(int nx, int ny, double x0, double y0, double spacing, std::vector<float> heights,
             std::vector<unsigned char> valid, std::string path, Eigen::Vector2d offset);

 private:
  std::vector<unsigned char> valid_;
  std::string path_;
  Eigen::Vector2d offset_;
};

}  // namespace sirvio::sim

// DtmTerrain::load (sim/dtm_terrain.h) on small GeoTIFFs built in GDAL's /vsimem/ from the
// bytes: the harness decodes a raster description (size up to 9x9, band type and count,
// geotransform, projection, nodata, scale, offset, unit, the requested band, the options)
// and the pixel values, all taken raw from the bytes so that NaN, inf and huge numbers come
// up. Invariants of a loaded terrain: the raster's size, a positive finite spacing, finite
// bounds, offset and heights (every post), isValid() false outside the bounds.
#include <cpl_vsi.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>

#include "sim/terrain/dtm_terrain.h"
#include "test/fuzz/fuzz_support.h"

using namespace sirvio;

namespace {

// Reads the input front to back; past its end every value is zero.
class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  // Eight bytes as the bits of a double: any value, NaN and inf included.
  double number() {
    uint64_t bits = 0;
    for (int k = 0; k < 8; ++k) bits |= static_cast<uint64_t>(byte()) << (8 * k);
    double value;
    std::memcpy(&value, &bits, sizeof(value));
    return value;
  }

 private:
  const uint8_t* data_;
  size_t size_, pos_ = 0;
};

const GDALDataType kTypes[] = {GDT_Float32, GDT_Float64, GDT_Int16, GDT_Byte, GDT_UInt16, GDT_Int32};
const char* const kUnits[] = {"", "m", "km", "metres", "Meters", "ft", "degree", "KILOMETRE"};

// The raster the bytes describe, written as a GeoTIFF at path; false when GDAL refuses to
// write it (not the loader's concern).
bool writeRaster(Bytes& in, const std::string& path) {
  const int w = in.byte() % 10, h = in.byte() % 10;
  const GDALDataType type = kTypes[in.byte() % (sizeof(kTypes) / sizeof(kTypes[0]))];
  const uint8_t flags = in.byte();
  const int bands = 1 + (flags & 1);
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (!gtiff || w == 0 || h == 0) return false;
  std::unique_ptr<GDALDataset> ds(gtiff->Create(path.c_str(), w, h, bands, type, nullptr));
  if (!ds) return false;
  if (flags & 2) {
    double gt[6];
    for (double& g : gt) g = in.number();
    // Most inputs should get past the geotransform checks: keep it north-up and square
    // unless the bytes say otherwise.
    if (flags & 4) {
      gt[2] = gt[4] = 0.0;
      gt[5] = -gt[1];
    }
    ds->SetGeoTransform(gt);
  }
  const int srs_kind = (flags >> 3) & 3;
  if (srs_kind) {
    OGRSpatialReference srs;
    const OGRErr err = srs_kind == 1   ? srs.importFromEPSG(32611)  // UTM, metres
                       : srs_kind == 2 ? srs.importFromEPSG(4326)   // degrees
                                       : srs.importFromEPSG(2227);  // US feet
    if (err == OGRERR_NONE) ds->SetSpatialRef(&srs);
  }
  GDALRasterBand* band = ds->GetRasterBand(1);
  if (flags & 32) band->SetNoDataValue(in.number());
  if (flags & 64) band->SetScale(in.number());
  if (flags & 128) band->SetOffset(in.number());
  band->SetUnitType(kUnits[in.byte() % (sizeof(kUnits) / sizeof(kUnits[0]))]);
  std::vector<double> pixels(static_cast<size_t>(w) * h);
  for (double& p : pixels) {
    // A pixel is a small integer most of the time (a plausible height), a raw double else.
    const uint8_t tag = in.byte();
    p = tag < 200 ? tag - 100.0 : in.number();
  }
  CPLPushErrorHandler(CPLQuietErrorHandler);
  const CPLErr err = band->RasterIO(GF_Write, 0, 0, w, h, pixels.data(), w, h, GDT_Float64, 0, 0);
  CPLPopErrorHandler();
  return err == CE_None;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static std::once_flag registered;
  std::call_once(registered, [] {
    GDALAllRegister();
    CPLSetErrorHandler(CPLQuietErrorHandler);
  });
  const std::string path = "/vsimem/sirvio_fuzz_dtm.tif";
  Bytes in(data, size);
  sim::TerrainOptions options;
  options.type = "dtm";
  options.dtm_path = path;
  const uint8_t choice = in.byte();
  options.dtm_band = 1 + choice % 3;
  options.dtm_center = (choice & 4) != 0;
  options.dtm_nodata_fill_m = (choice & 8) ? in.number() : 0.0;
  const bool written = writeRaster(in, path);
  if (written) {
    std::shared_ptr<const sim::DtmTerrain> dtm;
    if (fuzz::readsOrRejects([&] { dtm = sim::DtmTerrain::load(options); }, path)) {
      FUZZ_EXPECT(dtm != nullptr, "load returned no terrain");
      FUZZ_EXPECT(std::isfinite(dtm->spacing()) && dtm->spacing() > 0.0, "bad spacing");
      const Eigen::AlignedBox2d b = dtm->bounds();
      FUZZ_EXPECT(b.min().allFinite() && b.max().allFinite(), "bounds not finite");
      FUZZ_EXPECT(dtm->projectedOffset().allFinite(), "projected offset not finite");
      for (int j = 0; j < dtm->ny(); ++j)
        for (int i = 0; i < dtm->nx(); ++i)
          FUZZ_EXPECT(std::isfinite(dtm->post(i, j)), "a post height is not finite");
      FUZZ_EXPECT(std::isfinite(dtm->height(b.center().x(), b.center().y())),
                  "height at the centre not finite");
      // Far enough out that rounding cannot bring it back to the edge.
      const double outside = b.max().x() + std::max(dtm->spacing(), 1.0 + std::abs(b.max().x()));
      FUZZ_EXPECT(!dtm->isValid(outside, b.center().y()), "valid outside the bounds");
    }
  }
  VSIUnlink(path.c_str());
  VSIUnlink((path + ".aux.xml").c_str());
  return 0;
}

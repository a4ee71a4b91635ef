#include <gtest/gtest.h>

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "sim/terrain/dtm_terrain.h"
#include "sim/terrain/terrain_factory.h"
#include "test/support/temp_dir.h"

namespace sirvio::sim {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 40, kH = 30;
constexpr double kSpacing = 2.0;       // m per post
constexpr float kHiriseNodata = -3.4028226550889045e+38f;

// The test surface in projected coordinates relative to the raster's centre: a plane plus a
// bump, so that bilinear interpolation between posts is exact only on the plane part.
double surface(double e, double n) { return 1500.0 + 0.2 * e - 0.1 * n; }

// Row r, column c of a north-up raster whose centre is at (0, 0): pixel-centre coordinates.
double eastOf(int c) { return (c - 0.5 * (kW - 1)) * kSpacing; }
double northOf(int r) { return (0.5 * (kH - 1) - r) * kSpacing; }

std::vector<float> rasterRows(float nodata, int hole_r, int hole_c) {
  std::vector<float> v(kW * kH);
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c) v[r * kW + c] = static_cast<float>(surface(eastOf(c), northOf(r)));
  v[hole_r * kW + hole_c] = nodata;
  return v;
}

void writeGeoTiff(const fs::path& path, const char* unit) {
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  ASSERT_NE(driver, nullptr);
  std::unique_ptr<GDALDataset> ds(driver->Create(path.c_str(), kW, kH, 1, GDT_Float32, nullptr));
  ASSERT_NE(ds, nullptr);
  // Projected origin 1000 km east, 2000 km north (an equirectangular Mars grid, metres).
  double gt[6] = {1e6 - 0.5 * kW * kSpacing, kSpacing, 0.0, 2e6 + 0.5 * kH * kSpacing, 0.0, -kSpacing};
  ds->SetGeoTransform(gt);
  OGRSpatialReference srs;
  srs.SetProjCS("Mars equirectangular");
  srs.SetGeogCS("Mars 2000", "D_Mars_2000", "Mars_2000_IAU_IAG", 3396190.0, 169.8944472236118);
  srs.SetEquirectangular(0.0, 0.0, 0.0, 0.0);
  srs.SetLinearUnits(SRS_UL_METER, 1.0);
  ds->SetSpatialRef(&srs);
  GDALRasterBand* band = ds->GetRasterBand(1);
  band->SetNoDataValue(-9999.0);
  band->SetUnitType(unit);
  auto rows = rasterRows(-9999.0f, 10, 7);
  ASSERT_EQ(band->RasterIO(GF_Write, 0, 0, kW, kH, rows.data(), kW, kH, GDT_Float32, 0, 0), CE_None);
}

// A PDS3 DTM as HiRISE ships them: an attached ODL label padded to whole records, then
// LINES × LINE_SAMPLES little-endian float32 (PC_REAL), nodata -3.4028226550889045e+38.
// GDAL reads PDS3 but does not write it, so the test writes the bytes itself.
void writePds3(const fs::path& path) {
  const int record_bytes = kW * 4;
  const int label_records = 20;  // 20 × 160 bytes of label
  std::ostringstream label;
  label << "PDS_VERSION_ID = PDS3\r\n"
        << "RECORD_TYPE = FIXED_LENGTH\r\n"
        << "RECORD_BYTES = " << record_bytes << "\r\n"
        << "FILE_RECORDS = " << label_records + kH << "\r\n"
        << "LABEL_RECORDS = " << label_records << "\r\n"
        << "^IMAGE = " << label_records + 1 << "\r\n"
        << "OBJECT = IMAGE\r\n"
        << "  LINES = " << kH << "\r\n"
        << "  LINE_SAMPLES = " << kW << "\r\n"
        << "  BANDS = 1\r\n"
        << "  SAMPLE_TYPE = PC_REAL\r\n"
        << "  SAMPLE_BITS = 32\r\n"
        << "  UNIT = METER\r\n"
        << "  MISSING_CONSTANT = 16#FF7FFFFB#\r\n"
        << "END_OBJECT = IMAGE\r\n"
        << "OBJECT = IMAGE_MAP_PROJECTION\r\n"
        << "  MAP_PROJECTION_TYPE = \"EQUIRECTANGULAR\"\r\n"
        << "  A_AXIS_RADIUS = 3396.19 <KM>\r\n"
        << "  B_AXIS_RADIUS = 3396.19 <KM>\r\n"
        << "  C_AXIS_RADIUS = 3396.19 <KM>\r\n"
        << "  CENTER_LATITUDE = 0.0 <DEG>\r\n"
        << "  CENTER_LONGITUDE = 0.0 <DEG>\r\n"
        << "  MAP_SCALE = " << kSpacing << " <METERS/PIXEL>\r\n"
        << "  LINE_PROJECTION_OFFSET = -250000.5 <PIXEL>\r\n"
        << "  SAMPLE_PROJECTION_OFFSET = 125000.5 <PIXEL>\r\n"
        << "  LINE_FIRST_PIXEL = 1\r\n"
        << "  LINE_LAST_PIXEL = " << kH << "\r\n"
        << "  SAMPLE_FIRST_PIXEL = 1\r\n"
        << "  SAMPLE_LAST_PIXEL = " << kW << "\r\n"
        << "END_OBJECT = IMAGE_MAP_PROJECTION\r\n"
        << "END\r\n";
  std::string text = label.str();
  ASSERT_LT(text.size(), static_cast<size_t>(record_bytes * label_records));
  text.resize(record_bytes * label_records, ' ');
  std::ofstream out(path, std::ios::binary);
  out.write(text.data(), text.size());
  const auto rows = rasterRows(kHiriseNodata, 3, 30);
  out.write(reinterpret_cast<const char*>(rows.data()), rows.size() * sizeof(float));
}

void expectSurface(const DtmTerrain& dtm, int hole_r, int hole_c) {
  EXPECT_DOUBLE_EQ(dtm.spacing(), kSpacing);
  EXPECT_EQ(dtm.nx(), kW);
  EXPECT_EQ(dtm.ny(), kH);
  // Centred: post coordinates are the pixel centres relative to the raster centre.
  EXPECT_NEAR(dtm.bounds().min().x(), eastOf(0), 1e-9);
  EXPECT_NEAR(dtm.bounds().max().y(), northOf(0), 1e-9);
  const double he = eastOf(hole_c), hn = northOf(hole_r);
  for (double e = eastOf(1); e < eastOf(kW - 2); e += 0.77)
    for (double n = northOf(kH - 2); n < northOf(1); n += 0.91) {
      if (std::fabs(e - he) < 2.5 * kSpacing && std::fabs(n - hn) < 2.5 * kSpacing) continue;
      ASSERT_NEAR(dtm.height(e, n), surface(e, n), 1e-3) << e << " " << n;
    }
  EXPECT_FALSE(dtm.isValid(he, hn));
  EXPECT_TRUE(dtm.isValid(he + 2 * kSpacing, hn));
  // The hole takes a neighbour's height, not the nodata value.
  EXPECT_LT(std::fabs(dtm.height(he, hn) - surface(he, hn)), 0.5);
  // A ray straight down meets the surface.
  const auto hit = dtm.intersect(Eigen::Vector3d(5.3, -4.1, 3000.0), -Eigen::Vector3d::UnitZ(), 1e4);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->point.z(), surface(5.3, -4.1), 1e-3);
}

TEST(DtmTerrain, GeoTiffRoundTrip) {
  const test::TempDir dir;
  const fs::path path = dir.path() / "dtm.tif";
  writeGeoTiff(path, "metre");
  TerrainOptions o;
  o.type = "dtm";
  o.dtm_path = path.string();
  const auto dtm = DtmTerrain::load(o);
  expectSurface(*dtm, 10, 7);
  EXPECT_NEAR(dtm->projectedOffset().x(), 1e6, 1e-6);
  EXPECT_NEAR(dtm->projectedOffset().y(), 2e6, 1e-6);
  // Through the factory as well.
  EXPECT_NEAR(makeTerrain(o)->height(0.0, 0.0), surface(0.0, 0.0), 1e-3);
  // Not centred: world coordinates are the projected ones.
  o.dtm_center = false;
  const auto raw = DtmTerrain::load(o);
  EXPECT_NEAR(raw->height(1e6 + 3.0, 2e6 - 2.0), surface(3.0, -2.0), 1e-3);
}

TEST(DtmTerrain, KilometreUnitsAreScaledAndOthersRejected) {
  const test::TempDir tmp;
  const fs::path& dir = tmp.path();
  writeGeoTiff(dir / "km.tif", "km");
  TerrainOptions o;
  o.type = "dtm";
  o.dtm_path = (dir / "km.tif").string();
  EXPECT_NEAR(DtmTerrain::load(o)->height(0, 0), 1000.0 * surface(0, 0), 1.0);
  writeGeoTiff(dir / "ft.tif", "furlong");
  o.dtm_path = (dir / "ft.tif").string();
  try {
    DtmTerrain::load(o);
    FAIL() << "no error for a unit that is not metres";
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), o.dtm_path);
    EXPECT_NE(e.reason().find("furlong"), std::string::npos);
  }
}

TEST(DtmTerrain, Pds3RoundTrip) {
  const test::TempDir dir;
  const fs::path path = dir.path() / "DTEEC_TEST.IMG";
  writePds3(path);
  TerrainOptions o;
  o.type = "dtm";
  o.dtm_path = path.string();
  const auto dtm = DtmTerrain::load(o);
  expectSurface(*dtm, 3, 30);
}

TEST(DtmTerrain, MissingOrUnreadableFileNamesTheFile) {
  TerrainOptions o;
  o.type = "dtm";
  o.dtm_path = "/nonexistent/dir/DTEEC_missing.IMG";
  try {
    makeTerrain(o);
    FAIL() << "no error for a missing DTM";
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), o.dtm_path);
    EXPECT_NE(e.reason().find("not found"), std::string::npos);
  }
  const test::TempDir dir;
  const fs::path junk = dir.path() / "junk.tif";
  std::ofstream(junk) << "this is not a raster";
  o.dtm_path = junk.string();
  try {
    makeTerrain(o);
    FAIL() << "no error for an unreadable DTM";
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), o.dtm_path);
  }
  o.dtm_path.clear();
  EXPECT_THROW(makeTerrain(o), Error);
}

}  // namespace
}  // namespace sirvio::sim

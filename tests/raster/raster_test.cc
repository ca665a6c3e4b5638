#include "survey/raster/raster.h"

#include <GeographicLib/UTMUPS.hpp>
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iterator>
#include <limits>

#include "survey/util/error.h"

#include "test_support.h"

namespace survey::raster {
namespace {

// Writes a GeoTIFF with GDAL directly: `bands` bands of `type`, band b pixel
// (x, y) = fill(b, x, y); optional alpha as the last band, optional nodata.
template <typename F>
void WriteRaw(const std::string& path,
              int w,
              int h,
              int bands,
              GDALDataType type,
              F fill,
              bool alpha_last,
              std::optional<double> nodata,
              const double* gt,
              int epsg) {
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDataset* ds = drv->Create(path.c_str(), w, h, bands, type, nullptr);
  ASSERT_NE(ds, nullptr);
  if (gt) {
    double g[6];
    std::copy(gt, gt + 6, g);
    ds->SetGeoTransform(g);
    OGRSpatialReference srs;
    srs.importFromEPSG(epsg);
    ds->SetSpatialRef(&srs);
  }
  std::vector<double> buf(static_cast<size_t>(w) * h);
  for (int b = 0; b < bands; ++b) {
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) buf[y * w + x] = fill(b, x, y);
    }
    GDALRasterBand* band = ds->GetRasterBand(b + 1);
    ASSERT_EQ(band->RasterIO(GF_Write, 0, 0, w, h, buf.data(), w, h, GDT_Float64, 0, 0), CE_None);
    if (alpha_last && b == bands - 1) {
      band->SetColorInterpretation(GCI_AlphaBand);
    } else if (b == 3) {
      band->SetColorInterpretation(GCI_Undefined);  // as NAIP's near infrared
    }
    if (nodata) band->SetNoDataValue(*nodata);
  }
  GDALClose(ds);
}

const double kUtmGt[6] = {362000.0, 0.5, 0.0, 4105000.0, 0.0, -0.5};

TEST(Raster, RgbaAlphaMarksInvalid) {
  testing::TempDir tmp;
  const std::string p = tmp.Path("rgba.tif");
  WriteRaw(
      p,
      40,
      30,
      4,
      GDT_Byte,
      [](int b, int x, int) { return b == 3 ? (x < 10 ? 0.0 : 255.0) : 50.0 * (b + 1); },
      true,
      std::nullopt,
      kUtmGt,
      32615);
  RasterReader r(p);
  EXPECT_EQ(r.info().layout, BandLayout::kRgb);
  EXPECT_EQ(r.info().alpha_band, 4);
  Image im = r.ReadAll();
  EXPECT_EQ(im.colour.type(), CV_8UC3);
  EXPECT_EQ(im.colour.at<cv::Vec3b>(5, 20), cv::Vec3b(150, 100, 50));  // BGR
  EXPECT_EQ(cv::countNonZero(im.valid), 30 * 30);
  EXPECT_EQ(im.valid.at<uint8_t>(0, 0), 0);
  EXPECT_NEAR(im.gsd_m, 0.5, 0.002);  // UTM scale factor near 0.9996-1.0004
}

TEST(Raster, NodataNeedsEveryBand) {
  testing::TempDir tmp;
  const std::string p = tmp.Path("nodata.tif");
  // Band 0 is 0 on the left half; bands 1-2 are 0 only in the top-left 5x5.
  WriteRaw(
      p,
      20,
      20,
      3,
      GDT_Byte,
      [](int b, int x, int y) {
        if (b == 0) return x < 10 ? 0.0 : 90.0;
        return (x < 5 && y < 5) ? 0.0 : 90.0;
      },
      false,
      0.0,
      kUtmGt,
      32615);
  Image im = ReadImage(p);
  EXPECT_EQ(cv::countNonZero(im.valid == 0), 25) << "only pixels where all bands are nodata";
}

TEST(Raster, SixteenBitScaledByPercentile) {
  testing::TempDir tmp;
  const std::string p = tmp.Path("u16.tif");
  WriteRaw(
      p,
      100,
      100,
      1,
      GDT_UInt16,
      [](int, int x, int y) { return 20.0 * ((x + y) % 100); },
      false,
      std::nullopt,
      kUtmGt,
      32615);
  RasterReader r(p);
  EXPECT_EQ(r.info().layout, BandLayout::kGray);
  EXPECT_EQ(r.info().data_type, "UInt16");
  const double max = r.scale_max()[0];
  EXPECT_GT(max, 1900.0);
  EXPECT_LE(max, 1980.0);
  Image im = r.ReadAll();
  EXPECT_EQ(im.colour.type(), CV_8UC1);
  EXPECT_EQ(im.colour.at<uint8_t>(0, 50), cv::saturate_cast<uint8_t>(1000.0 * 255.0 / max));
}

TEST(Raster, FourBandsWithoutAlphaAreRgbNir) {
  testing::TempDir tmp;
  const std::string p = tmp.Path("rgbn.tif");
  WriteRaw(
      p,
      16,
      16,
      4,
      GDT_Byte,
      [](int b, int, int) { return 10.0 * (b + 1); },
      false,
      std::nullopt,
      kUtmGt,
      26914);
  Image im = ReadImage(p);
  EXPECT_EQ(im.layout, BandLayout::kRgbNir);
  EXPECT_EQ(im.nir.at<uint8_t>(3, 3), 40);
  EXPECT_EQ(im.colour.at<cv::Vec3b>(3, 3), cv::Vec3b(30, 20, 10));
}

TEST(Raster, UnsupportedBandCountAndBadFiles) {
  testing::TempDir tmp;
  const std::string p = tmp.Path("two.tif");
  WriteRaw(
      p, 8, 8, 2, GDT_Byte, [](int, int, int) { return 1.0; }, false, std::nullopt, kUtmGt, 32615);
  EXPECT_THROW(RasterReader{p}, InputError);
  EXPECT_THROW(RasterReader{tmp.Path("missing.tif")}, InputError);
  EXPECT_THROW(RasterReader{tmp.path().string()}, InputError);
}

TEST(Raster, WindowGeoreferenceAndRotatedGsd) {
  testing::TempDir tmp;
  // A geotransform rotated by 30 degrees with 0.6 m pixels.
  const double a = 30.0 * M_PI / 180.0, s = 0.6;
  const double gt[6] = {
      362000.0, s * std::cos(a), s * std::sin(a), 4105000.0, s * std::sin(a), -s * std::cos(a)};
  const std::string p = tmp.Path("rot.tif");
  WriteRaw(
      p, 64, 48, 3, GDT_Byte, [](int, int x, int) { return x; }, false, std::nullopt, gt, 32615);
  RasterReader r(p);
  EXPECT_NEAR(r.info().gsd_m, 0.6, 0.003);
  Image im = r.Read(cv::Rect(10, 5, 20, 20));
  double mx, my;
  r.info().georef.map_from_pixel.MapFromPixel(10, 5, &mx, &my);
  EXPECT_NEAR(im.georef.map_from_pixel.gt[0], mx, 1e-9);
  EXPECT_NEAR(im.georef.map_from_pixel.gt[3], my, 1e-9);
  double px, py;
  im.georef.map_from_pixel.PixelFromMap(mx, my, &px, &py);
  EXPECT_NEAR(px, 0.0, 1e-9);
  EXPECT_NEAR(py, 0.0, 1e-9);
}

TEST(Raster, CrsTransformMatchesGeographicLib) {
  CrsTransform t(WktFromEpsg(32615), Wgs84Wkt());
  double x = 362000.0, y = 4105000.0;
  t.Transform(&x, &y);
  double lat, lon;
  GeographicLib::UTMUPS::Reverse(15, true, 362000.0, 4105000.0, lat, lon);
  EXPECT_NEAR(x, lon, 1e-8);  // traditional GIS order: x = longitude
  EXPECT_NEAR(y, lat, 1e-8);
  EXPECT_THROW(WktFromEpsg(999999), InputError);
}

TEST(Raster, WriteGeoTiffRoundTrip) {
  testing::TempDir tmp;
  cv::Mat labels(20, 30, CV_8UC1, cv::Scalar(3));
  labels(cv::Rect(0, 0, 5, 5)).setTo(0);
  GeoRef ref = GeoRef::FromEpsg(32615, 362000.0, 4105000.0, 0.5);
  WriteOptions wo;
  wo.nodata = 0;
  wo.colour_table = {{0, 0, 0, 0}, {255, 0, 0, 255}, {0, 255, 0, 255}, {0, 0, 255, 255}};
  WriteGeoTiff(tmp.Path("l.tif"), labels, ref, wo);
  GeoRef back;
  cv::Mat read = ReadLabelRaster(tmp.Path("l.tif"), &back);
  EXPECT_EQ(cv::countNonZero(read != labels), 0);
  EXPECT_TRUE(back.valid);
  EXPECT_EQ(back.map_from_pixel.gt, ref.map_from_pixel.gt);
  EXPECT_THROW(WriteGeoTiff(tmp.Path("no/such/dir/x.tif"), labels, ref), OutputError);
  wo.nodata = std::numeric_limits<double>::infinity();
  EXPECT_THROW(WriteGeoTiff(tmp.Path("l.tif"), labels, ref, wo), OptionError);
  // Only the output: no temporary left, the failed write kept the first.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(tmp.path()),
                          std::filesystem::directory_iterator()),
            1);
  EXPECT_EQ(cv::countNonZero(ReadLabelRaster(tmp.Path("l.tif")) != labels), 0);
}

}  // namespace
}  // namespace survey::raster

namespace survey::raster {
namespace {

TEST(Raster, NanNodataIsMaskedAndKeptOutOfTheStretch) {
  testing::TempDir tmp;
  const std::string p = tmp.Path("nan.tif");
  WriteRaw(
      p,
      40,
      40,
      3,
      GDT_Float32,
      [](int b, int x, int) { return x < 10 ? std::nan("") : 100.0 * (b + 1); },
      false,
      std::nan(""),
      kUtmGt,
      32615);
  RasterReader r(p);
  for (double m : r.scale_max()) EXPECT_DOUBLE_EQ(m, 300.0) << "one scale, NaN excluded";
  Image im = r.ReadAll();
  EXPECT_EQ(cv::countNonZero(im.valid == 0), 10 * 40);
  EXPECT_EQ(im.colour.at<cv::Vec3b>(5, 20), cv::Vec3b(255, 170, 85));  // B, G, R of 300/200/100
}

// Float rasters full of NaN (no nodata declared) or with infinities: no
// measurement, so invalid, never black pixels that classify as road.
TEST(Raster, NanAndInfinityInFloatBandsAreNodataWithoutADeclaredValue) {
  testing::TempDir tmp;
  const std::string p = tmp.Path("nan_undeclared.tif");
  WriteRaw(
      p,
      40,
      40,
      3,
      GDT_Float32,
      [](int b, int x, int y) {
        if (x < 10) return std::nan("");
        if (x < 15 && b == 1) return y < 20 ? HUGE_VAL : -HUGE_VAL;  // one band only
        return 100.0 * (b + 1);
      },
      false,
      std::nullopt,
      kUtmGt,
      32615);
  Image im = RasterReader(p).ReadAll();
  EXPECT_EQ(cv::countNonZero(im.valid == 0), 15 * 40) << "NaN columns and infinite ones";
  EXPECT_EQ(im.valid.at<uint8_t>(5, 20), 255);
}

TEST(Raster, ComplexBandsAreRefusedNamingTheFile) {
  testing::TempDir tmp;
  const std::string p = tmp.Path("complex.tif");
  GDALDataset* ds = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(
      p.c_str(), 16, 16, 3, GDT_CFloat32, nullptr);
  ASSERT_NE(ds, nullptr);
  GDALClose(ds);
  try {
    RasterReader r(p);
    FAIL() << "a complex raster was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("complex"), std::string::npos) << e.what();
  }
}

TEST(Raster, ImagesLargerThanMemoryAreRefusedUpFront) {
  EXPECT_NO_THROW(CheckFitsInMemory("small.tif", cv::Size(2000, 1600)));
  try {
    CheckFitsInMemory("huge.tif", cv::Size(100000, 100000));
    FAIL() << "100000 x 100000 px accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("huge.tif: 100000x100000 px"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace survey::raster

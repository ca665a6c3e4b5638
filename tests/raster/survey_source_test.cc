#include "survey/raster/survey_source.h"

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>

#include "survey/util/error.h"

#include "test_support.h"

namespace survey::raster {
namespace {

// A GeoTIFF of constant bands (CV_8U or CV_16U values), optionally with a
// last alpha band that is 0 in the left `alpha_zero_cols` columns.
struct TestRaster {
  int width = 64, height = 48;
  std::vector<double> values{100, 150, 200};
  GDALDataType type = GDT_Byte;
  bool alpha = false;
  int alpha_zero_cols = 0;
  std::array<double, 6> gt{362000.0, 0.5, 0.0, 4105000.0, 0.0, -0.5};
  int epsg = 32615;

  void Write(const std::string& path) const {
    GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
    const int bands = static_cast<int>(values.size()) + (alpha ? 1 : 0);
    GDALDataset* ds = drv->Create(path.c_str(), width, height, bands, type, nullptr);
    ASSERT_NE(ds, nullptr);
    double g[6];
    std::copy(gt.begin(), gt.end(), g);
    ds->SetGeoTransform(g);
    OGRSpatialReference srs;
    srs.importFromEPSG(epsg);
    ds->SetSpatialRef(&srs);
    std::vector<double> buf(static_cast<size_t>(width) * height);
    for (int b = 0; b < bands; ++b) {
      const bool is_alpha = alpha && b == bands - 1;
      for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
          buf[y * width + x] = is_alpha ? (x < alpha_zero_cols ? 0.0 : 255.0) : values[b];
        }
      }
      GDALRasterBand* band = ds->GetRasterBand(b + 1);
      ASSERT_EQ(band->RasterIO(
                    GF_Write, 0, 0, width, height, buf.data(), width, height, GDT_Float64, 0, 0),
                CE_None);
      band->SetColorInterpretation(is_alpha ? GCI_AlphaBand
                                            : static_cast<GDALColorInterp>(GCI_RedBand + b));
    }
    GDALClose(ds);
  }
};

// A tile rotated by `deg` about its top-left corner at (x0, y0).
TestRaster Rotated(double x0, double y0, double deg) {
  TestRaster r;
  const double s = 0.5, c = std::cos(deg * M_PI / 180), n = std::sin(deg * M_PI / 180);
  r.gt = {x0, s * c, -s * n, y0, -s * n, -s * c};
  return r;
}

// Two tiles rotated by `deg`, the second one tile width further along its
// own rows, as adjacent scenes of one strip.
std::array<TestRaster, 2> RotatedPair(double deg) {
  const double c = std::cos(deg * M_PI / 180), n = std::sin(deg * M_PI / 180);
  return {Rotated(362000.0, 4105000.0, deg), Rotated(362000.0 + 32 * c, 4105000.0 - 32 * n, deg)};
}

// Writes both tiles and opens them as one survey.
std::unique_ptr<SurveySource> OpenPair(const testing::TempDir& tmp,
                                       const std::array<TestRaster, 2>& pair) {
  pair[0].Write(tmp.Path("a.tif"));
  pair[1].Write(tmp.Path("b.tif"));
  return std::make_unique<SurveySource>(
      std::vector<std::string>{tmp.Path("a.tif"), tmp.Path("b.tif")});
}

cv::Vec3b Bgr(const TestRaster& r) {
  return cv::Vec3b(static_cast<uchar>(r.values[2]),
                   static_cast<uchar>(r.values[1]),
                   static_cast<uchar>(r.values[0]));
}

TEST(SurveySource, SingleInputIsReadAsItIs) {
  testing::TempDir tmp;
  const TestRaster r = Rotated(362000.0, 4105000.0, 3.0);
  r.Write(tmp.Path("a.tif"));
  const SurveySource source({tmp.Path("a.tif")});
  EXPECT_EQ(source.mosaic(), SurveySource::Mosaic::kSingle);
  EXPECT_EQ(source.width(), r.width);
  EXPECT_EQ(source.georef().map_from_pixel.gt, r.gt);
  EXPECT_EQ(source.Read(cv::Rect(0, 0, 8, 8)).colour.at<cv::Vec3b>(3, 3), Bgr(r));
}

TEST(SurveySource, FolderOfNorthUpTilesIsOneVrt) {
  testing::TempDir tmp;
  TestRaster west, east;
  east.values = {10, 20, 30};
  east.gt[0] += west.width * 0.5;  // abuts on the east
  east.Write(tmp.Path("b_east.tif"));
  west.Write(tmp.Path("a_west.tif"));
  std::ofstream(tmp.Path("readme.txt")) << "not a raster\n";
  std::ofstream(tmp.Path("a_west.tif.aux.xml")) << "<PAMDataset/>\n";
  const SurveySource source({tmp.path().string()});
  ASSERT_EQ(source.files().size(), 2u);
  EXPECT_EQ(source.files()[0], tmp.Path("a_west.tif"));  // name order
  EXPECT_EQ(source.mosaic(), SurveySource::Mosaic::kVrt);
  EXPECT_EQ(source.width(), 2 * west.width);
  EXPECT_EQ(source.height(), west.height);
  EXPECT_EQ(source.georef().map_from_pixel.gt, west.gt);
  // A window across the seam: pixels kept exactly, all valid.
  const Image im = source.Read(cv::Rect(west.width - 10, 5, 20, 20));
  EXPECT_EQ(im.colour.at<cv::Vec3b>(0, 9), Bgr(west));
  EXPECT_EQ(im.colour.at<cv::Vec3b>(0, 10), Bgr(east));
  EXPECT_EQ(cv::countNonZero(im.valid), 20 * 20);
  EXPECT_EQ(source.OpenReader()->Read(cv::Rect(0, 0, 4, 4)).colour.at<cv::Vec3b>(1, 1), Bgr(west));
}

TEST(SurveySource, RotatedAlphaTilesAreWarpedOntoOneNorthUpGrid) {
  testing::TempDir tmp;
  // The left 8 columns of each tile are transparent.
  std::array<TestRaster, 2> pair = RotatedPair(5.0);
  auto& [a, b] = pair;
  a.alpha = b.alpha = true;
  a.alpha_zero_cols = b.alpha_zero_cols = 8;
  b.values = {10, 20, 30};
  const std::unique_ptr<SurveySource> opened = OpenPair(tmp, pair);
  const SurveySource& source = *opened;
  EXPECT_EQ(source.mosaic(), SurveySource::Mosaic::kWarpedVrt);
  const GeoRef& ref = source.georef();
  EXPECT_TRUE(ref.map_from_pixel.IsNorthUp());
  EXPECT_NEAR(ref.map_from_pixel.gt[1], 0.5, 1e-6);  // the native GSD
  EXPECT_NEAR(ref.map_from_pixel.gt[5], -0.5, 1e-6);
  EXPECT_EQ(source.info().layout, BandLayout::kRgb);
  EXPECT_GT(source.info().alpha_band, 0);
  // Union of the rotated footprints: 64 x 48 px tiles side by side, 5 deg.
  const double w = 2 * 64 * 0.5, h = 48 * 0.5, c = std::cos(5 * M_PI / 180),
               s = std::sin(5 * M_PI / 180);
  EXPECT_NEAR(source.width(), (w * c + h * s) / 0.5, 1.0);
  EXPECT_NEAR(source.height(), (w * s + h * c) / 0.5, 1.0);
  const Image all = source.Read(cv::Rect(0, 0, source.width(), source.height()));
  // Each tile's interior keeps its colour; the mosaic's corners, outside
  // both footprints, and the transparent columns are invalid.
  auto at = [&](const TestRaster& t, double px, double py) {
    double x = 0.0, y = 0.0, qx = 0.0, qy = 0.0;
    GeoTransform g;
    g.gt = t.gt;
    g.MapFromPixel(px, py, &x, &y);
    ref.map_from_pixel.PixelFromMap(x, y, &qx, &qy);
    return cv::Point(static_cast<int>(qx), static_cast<int>(qy));
  };
  EXPECT_EQ(all.colour.at<cv::Vec3b>(at(a, 40, 24)), Bgr(a));
  EXPECT_EQ(all.colour.at<cv::Vec3b>(at(b, 40, 24)), Bgr(b));
  EXPECT_EQ(all.valid.at<uchar>(at(a, 40, 24)), 255);
  EXPECT_EQ(all.valid.at<uchar>(at(b, 3, 24)), 0);
  EXPECT_EQ(all.valid.at<uchar>(0, source.width() - 1), 0);
  EXPECT_EQ(all.valid.at<uchar>(source.height() - 1, 0), 0);
  // About the footprint area minus the transparent columns is valid.
  const double valid_px = 2 * (64 - 8) * 48;
  EXPECT_NEAR(cv::countNonZero(all.valid), valid_px, 0.05 * valid_px);
}

TEST(SurveySource, SixteenBitRotatedTilesKeepWorking) {
  testing::TempDir tmp;
  std::array<TestRaster, 2> pair = RotatedPair(2.0);
  pair[0].type = pair[1].type = GDT_UInt16;
  pair[0].values = {400, 800, 1600};
  pair[1].values = {1600, 800, 400};
  const std::unique_ptr<SurveySource> opened = OpenPair(tmp, pair);
  const SurveySource& source = *opened;
  EXPECT_EQ(source.mosaic(), SurveySource::Mosaic::kWarpedVrt);
  EXPECT_EQ(source.info().data_type, "UInt16");
  EXPECT_EQ(source.info().layout, BandLayout::kRgb);
  const Image im = source.Read(cv::Rect(0, 0, source.width(), source.height()));
  // One stretch for all bands: 1600 -> 255 (the 99.5th percentile).
  const cv::Point centre(source.width() / 4, source.height() / 2);
  ASSERT_EQ(im.valid.at<uchar>(centre), 255);
  EXPECT_EQ(im.colour.at<cv::Vec3b>(centre), cv::Vec3b(255, 128, 64));
  EXPECT_EQ(im.valid.at<uchar>(0, source.width() - 1), 0);
}

TEST(SurveySource, RefusesMixedCrsAndOtherBadInputs) {
  testing::TempDir tmp;
  TestRaster utm, geographic;
  geographic.epsg = 4326;
  geographic.gt = {-94.5, 5e-6, 0.0, 37.06, 0.0, -5e-6};
  utm.Write(tmp.Path("utm.tif"));
  geographic.Write(tmp.Path("wgs84.tif"));
  try {
    SurveySource({tmp.Path("utm.tif"), tmp.Path("wgs84.tif")});
    FAIL() << "mixed CRS accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("mixed coordinate reference systems"), std::string::npos) << what;
    EXPECT_NE(what.find(tmp.Path("utm.tif")), std::string::npos) << what;
    EXPECT_NE(what.find(tmp.Path("wgs84.tif")), std::string::npos) << what;
    EXPECT_NE(what.find("UTM zone 15N"), std::string::npos) << what;
  }
  TestRaster gray = utm;
  gray.values = {7};
  gray.Write(tmp.Path("gray.tif"));
  EXPECT_THROW(SurveySource({tmp.Path("utm.tif"), tmp.Path("gray.tif")}), InputError);
  EXPECT_THROW(SurveySource({tmp.Path("utm.tif"), tmp.Path("utm.tif")}), InputError);
  EXPECT_THROW(SurveySource({tmp.Path("missing.tif")}), InputError);
  EXPECT_THROW(SurveySource(std::vector<std::string>{}), InputError);
  std::filesystem::create_directories(tmp.Path("empty"));
  EXPECT_THROW(SurveySource({tmp.Path("empty")}), InputError);
  TestRaster plain = utm;
  plain.epsg = 0;  // no CRS
  plain.Write(tmp.Path("plain.tif"));
  EXPECT_THROW(SurveySource({tmp.Path("plain.tif")}), InputError);
}

TEST(SurveySource, JoplinTilesMosaic) {
  std::vector<std::string> tiles;
  for (int t = 0; t < 3; ++t) {
    SURVEY_REQUIRE_DATA(path, StrCat("joplin/tiles/joplin_2009_tile", t, "_wgs84.tif"));
    tiles.push_back(path);
  }
  const SurveySource source(tiles);
  ASSERT_EQ(source.mosaic(), SurveySource::Mosaic::kWarpedVrt);
  const GeoRef& ref = source.georef();
  EXPECT_NEAR(source.info().gsd_m, 0.45, 0.02);
  // The union extent of the three rotated tiles, within a pixel.
  const double x_res = ref.map_from_pixel.gt[1], y_res = -ref.map_from_pixel.gt[5];
  EXPECT_NEAR(ref.map_from_pixel.gt[0], -94.5092534, x_res);  // tile 0 upper left
  EXPECT_NEAR(ref.map_from_pixel.gt[3], 37.0658428, y_res);   // tile 2 upper right
  EXPECT_NEAR(ref.map_from_pixel.gt[0] + source.width() * x_res, -94.4935827, x_res);
  EXPECT_NEAR(ref.map_from_pixel.gt[3] - source.height() * y_res, 37.0614813, y_res);
  // Square ground pixels.
  EXPECT_NEAR(x_res * 111320 * std::cos(37.06 * M_PI / 180), y_res * 111000, 0.01);
  // A 1024 x 1024 window across the seam of tiles 0 and 1 reads whole and
  // matches the direct read of tile 1 where tile 1 is.
  const RasterReader tile1(tiles[1]);
  double x = 0.0, y = 0.0, px = 0.0, py = 0.0;
  tile1.info().georef.map_from_pixel.MapFromPixel(200.5, 512.5, &x, &y);
  ref.map_from_pixel.PixelFromMap(x, y, &px, &py);
  const cv::Rect window(static_cast<int>(px) - 600, static_cast<int>(py) - 512, 1024, 1024);
  const Image im = source.Read(window);
  EXPECT_EQ(im.width(), 1024);
  EXPECT_GT(cv::countNonZero(im.valid), 0.98 * 1024 * 1024);
  const cv::Mat direct = tile1.Read(cv::Rect(180, 492, 41, 41)).colour;
  const cv::Mat mosaic = im.colour(
      cv::Rect(static_cast<int>(px) - window.x - 20, static_cast<int>(py) - window.y - 20, 41, 41));
  cv::Mat direct_gray, mosaic_gray;
  cv::cvtColor(direct, direct_gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(mosaic, mosaic_gray, cv::COLOR_BGR2GRAY);
  // Same scene, resampled: close in the mean and strongly correlated.
  EXPECT_NEAR(cv::mean(direct_gray)[0], cv::mean(mosaic_gray)[0], 2.0);
  cv::Mat corr;
  cv::matchTemplate(mosaic_gray, direct_gray, corr, cv::TM_CCOEFF_NORMED);
  EXPECT_GT(corr.at<float>(0, 0), 0.9);
}

}  // namespace
}  // namespace survey::raster

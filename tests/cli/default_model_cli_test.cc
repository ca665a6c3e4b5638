// `survey classify` and `survey extract` without --model use the bundled
// default model; imagery it does not suit gets one clear line and exit 4.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <fstream>
#include <vector>

#include "cli_support.h"
#include "test_support.h"

namespace survey {
namespace {

using testing::ExpectOneErrorLine;
using testing::RunSurvey;
using Result = testing::CliResult;

TEST(CliDefaultModel, ExtractAndClassifyWithoutModel) {
  testing::TempDir tmp;
  Result r = RunSurvey(
      "synth --out " + tmp.Path("scene") + " --years 1 --width-m 300 --height-m 200", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string image = tmp.Path("scene/year1.tif");
  r = RunSurvey("extract " + image + " -o " + tmp.Path("out.geojson"), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string json = testing::Slurp(tmp.Path("out.geojson"));
  // The bundled model is trained on real imagery and is not meant for the
  // synthetic palette (road recall ~0.06 there): that it finds roads is
  // checked on real imagery below.
  EXPECT_NE(json.find("\"FeatureCollection\""), std::string::npos) << json.substr(0, 200);

  r = RunSurvey("classify " + image + " -o " + tmp.Path("labels.tif") + " --truth " +
                    tmp.Path("scene/year1_labels.tif") + " --report " + tmp.Path("report.json"),
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(testing::Slurp(tmp.Path("report.json")).find("\"road\""), std::string::npos);

  r = RunSurvey("extract --help", tmp);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("default_rgb.yaml"), std::string::npos) << "help names the default";
}

TEST(CliDefaultModel, ExtractFindsRoadsOnRealImagery) {
  SURVEY_REQUIRE_DATA(image, "joplin/joplin_2009_utm15n.tif");
  testing::TempDir tmp;
  const Result r =
      RunSurvey("extract " + image + " --window 0,0,1000,1028 -o " + tmp.Path("out.geojson"), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string json = testing::Slurp(tmp.Path("out.geojson"));
  // The west third of the 2009 mosaic: 5 N-S streets and 2 cross streets.
  size_t points = 0;
  for (size_t at = json.find("\"Point\""); at != std::string::npos;
       at = json.find("\"Point\"", at + 1)) {
    ++points;
  }
  EXPECT_NE(json.find("LineString"), std::string::npos) << "the default model finds roads";
  EXPECT_GE(points, 8u) << "intersections";
}

TEST(CliDefaultModel, FourBandImageWithoutModelIsRefused) {
  testing::TempDir tmp;
  // A georeferenced 4-band (R, G, B, NIR) GeoTIFF at 0.5 m.
  GDALAllRegister();
  // PHOTOMETRIC=MINISBLACK: GDAL's default would make the fourth band alpha.
  char* options[] = {const_cast<char*>("PHOTOMETRIC=MINISBLACK"), nullptr};
  GDALDataset* ds = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(
      tmp.Path("rgbn.tif").c_str(), 64, 64, 4, GDT_Byte, options);
  ASSERT_NE(ds, nullptr);
  double gt[6] = {362000.0, 0.5, 0.0, 4105000.0, 0.0, -0.5};
  ds->SetGeoTransform(gt);
  OGRSpatialReference srs;
  srs.importFromEPSG(32615);
  ds->SetSpatialRef(&srs);
  std::vector<unsigned char> band(64 * 64);
  for (int b = 1; b <= 4; ++b) {
    std::fill(band.begin(), band.end(), static_cast<unsigned char>(80 + 10 * b));
    ASSERT_EQ(
        ds->GetRasterBand(b)->RasterIO(GF_Write, 0, 0, 64, 64, band.data(), 64, 64, GDT_Byte, 0, 0),
        CE_None);
  }
  GDALClose(ds);
  for (const char* verb : {"extract", "classify"}) {
    const std::string out = std::string(verb) == "extract" ? "out.geojson" : "out.tif";
    Result r =
        RunSurvey(std::string(verb) + " " + tmp.Path("rgbn.tif") + " -o " + tmp.Path(out), tmp);
    EXPECT_EQ(r.exit_code, 4) << verb << ": " << r.err;
    ExpectOneErrorLine(r, "bundled default model is for 'rgb'");
    std::ifstream written(tmp.Path(out));
    EXPECT_FALSE(written.good()) << verb << " wrote " << out;
  }
}

}  // namespace
}  // namespace survey

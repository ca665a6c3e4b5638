// `survey classify` and `survey extract` without --model use the bundled
// default model; imagery it does not suit gets one clear line and exit 4.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <vector>

#include "survey/classify/default_model.h"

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

// Every bundled model records its training images' radiometry
// (tools/train_default_model.sh radiometry), so `--normalise envelope` runs
// on pan (fine and coarse gray models) and NAIP (rgbn) as on RGB: a
// transform is measured and printed, no "records no training radiometry"
// warning.
TEST(CliDefaultModel, NormaliseEnvelopeOnEveryBandLayout) {
  const char* images[] = {"atlanta/atlanta_pan_utm16n.tif",
                          "chicago_spot/chicago_spot_nad27_utm16n.tif",
                          "naip_nd/naip_nd_20200831.tif"};
  for (const char* name : images) {
    SURVEY_REQUIRE_DATA(image, name);
    testing::TempDir tmp;
    const Result r =
        RunSurvey("extract " + image + " --normalise envelope -o " + tmp.Path("out.geojson"), tmp);
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
    std::printf("%s: %s\n", name, r.err.substr(0, r.err.find('\n')).c_str());
    EXPECT_NE(r.err.find("radiometric normalisation (envelope)"), std::string::npos)
        << name << ": " << r.err;
    EXPECT_EQ(r.err.find("records no training radiometry"), std::string::npos)
        << name << ": " << r.err;
  }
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

// A georeferenced `bands`-band Byte GeoTIFF (R, G, B, NIR or gray) of
// `size` px at `gsd` m, each band a flat value with a brighter cross.
void WriteBands(const std::string& path, int bands, int size, double gsd) {
  GDALAllRegister();
  // PHOTOMETRIC=MINISBLACK: GDAL's default would make a fourth band alpha.
  char* options[] = {const_cast<char*>("PHOTOMETRIC=MINISBLACK"), nullptr};
  GDALDataset* ds = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(
      path.c_str(), size, size, bands, GDT_Byte, options);
  ASSERT_NE(ds, nullptr);
  double gt[6] = {362000.0, gsd, 0.0, 4105000.0, 0.0, -gsd};
  ds->SetGeoTransform(gt);
  OGRSpatialReference srs;
  srs.importFromEPSG(32615);
  ds->SetSpatialRef(&srs);
  std::vector<unsigned char> band(static_cast<size_t>(size) * size);
  for (int b = 1; b <= bands; ++b) {
    for (int y = 0; y < size; ++y) {
      for (int x = 0; x < size; ++x) {
        const bool cross = std::abs(x - size / 2) < 3 || std::abs(y - size / 2) < 3;
        band[static_cast<size_t>(y) * size + x] =
            static_cast<unsigned char>((cross ? 140 : 70) + 10 * b);
      }
    }
    ASSERT_EQ(ds->GetRasterBand(b)->RasterIO(
                  GF_Write, 0, 0, size, size, band.data(), size, size, GDT_Byte, 0, 0),
              CE_None);
  }
  GDALClose(ds);
}

// Every band layout has a bundled default; a given model of another layout
// is used through the documented band mapping (rgbn image, rgb model: bands
// 1-3), or refused in one line naming both layouts, writing nothing.
TEST(CliDefaultModel, EveryBandLayoutAndModelsOfAnotherLayout) {
  testing::TempDir tmp;
  WriteBands(tmp.Path("rgbn_5m.tif"), 4, 256, 5.0);
  WriteBands(tmp.Path("rgbn.tif"), 4, 128, 0.5);
  WriteBands(tmp.Path("gray.tif"), 1, 128, 0.5);
  WriteBands(tmp.Path("gray_10m.tif"), 1, 256, 10.0);
  for (const char* image : {"rgbn_5m.tif", "gray.tif", "gray_10m.tif"}) {
    for (const char* verb : {"extract", "classify"}) {
      const std::string out = std::string(verb) == "extract" ? "out.geojson" : "out.tif";
      Result r = RunSurvey(std::string(verb) + " " + tmp.Path(image) + " -o " + tmp.Path(out), tmp);
      EXPECT_EQ(r.exit_code, 0) << verb << " " << image << ": " << r.err;
    }
  }
  // The bundled RGB model as a model file.
  {
    const std::string_view yaml = classify::DefaultModelYaml(raster::BandLayout::kRgb, 0.5);
    std::ofstream(tmp.Path("rgb.yml")) << yaml;
  }
  Result mapped = RunSurvey("extract " + tmp.Path("rgbn.tif") + " -m " + tmp.Path("rgb.yml") +
                                " -o " + tmp.Path("mapped.geojson"),
                            tmp);
  EXPECT_EQ(mapped.exit_code, 0) << mapped.err;
  EXPECT_NE(mapped.err.find("classified on bands 1-3 (R, G, B)"), std::string::npos) << mapped.err;
  for (const char* verb : {"extract", "classify"}) {
    const std::string out = std::string(verb) == "extract" ? "refused.geojson" : "refused.tif";
    Result r = RunSurvey(std::string(verb) + " " + tmp.Path("gray.tif") + " -m " +
                             tmp.Path("rgb.yml") + " -o " + tmp.Path(out),
                         tmp);
    EXPECT_EQ(r.exit_code, 4) << verb << ": " << r.err;
    ExpectOneErrorLine(
        r, "has band layout 'gray' (1 colour bands) but the model was trained on 'rgb'");
    std::ifstream written(tmp.Path(out));
    EXPECT_FALSE(written.good()) << verb << " wrote " << out;
  }
  // Ingest maps every tile the same way, and refuses before it creates the
  // store.
  Result ingested =
      RunSurvey("ingest " + tmp.Path("rgbn.tif") + " -m " + tmp.Path("rgb.yml") + " --db " +
                    tmp.Path("mapped.gpkg") + " --survey a --date 2020-01-01 --threads 1 -q",
                tmp);
  EXPECT_EQ(ingested.exit_code, 0) << ingested.err;
  Result refused =
      RunSurvey("ingest " + tmp.Path("gray.tif") + " -m " + tmp.Path("rgb.yml") + " --db " +
                    tmp.Path("refused.gpkg") + " --survey a --date 2020-01-01 --threads 1 -q",
                tmp);
  EXPECT_EQ(refused.exit_code, 4) << refused.err;
  ExpectOneErrorLine(refused, "but the model was trained on 'rgb'");
  EXPECT_FALSE(std::ifstream(tmp.Path("refused.gpkg")).good()) << "no store left behind";
}

}  // namespace
}  // namespace survey

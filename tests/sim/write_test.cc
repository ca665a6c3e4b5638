// WriteScene: the files it writes are readable by GDAL/OGR and agree with
// the in-memory scene.
#include <gdal.h>
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "survey/raster/georef.h"
#include "survey/sim/scene.h"
#include "survey/util/error.h"

#include "test_support.h"

namespace survey::sim {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class WriteSceneTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SceneOptions o;
    o.seed = 11;
    scene_ = new Scene(GenerateScene(o));
  }
  static void TearDownTestSuite() {
    delete scene_;
    scene_ = nullptr;
  }
  static Scene* scene_;
};

Scene* WriteSceneTest::scene_ = nullptr;

TEST_F(WriteSceneTest, GeoTiffsHaveSizeGeotransformAndCrs) {
  testing::TempDir dir;
  WriteScene(*scene_, dir.Path("out"));
  for (const Epoch& e : scene_->epochs) {
    SCOPED_TRACE(e.name);
    GDALDatasetH ds = GDALOpen(dir.Path("out/" + e.name + ".tif").c_str(), GA_ReadOnly);
    ASSERT_NE(ds, nullptr);
    EXPECT_EQ(GDALGetRasterXSize(ds), 1024);
    EXPECT_EQ(GDALGetRasterYSize(ds), 1024);
    EXPECT_EQ(GDALGetRasterCount(ds), 3);
    double gt[6];
    ASSERT_EQ(GDALGetGeoTransform(ds, gt), CE_None);
    for (int k = 0; k < 6; ++k) EXPECT_DOUBLE_EQ(gt[k], e.georef.map_from_pixel.gt[k]);
    OGRSpatialReference srs(GDALGetProjectionRef(ds));
    srs.AutoIdentifyEPSG();
    ASSERT_NE(srs.GetAuthorityCode(nullptr), nullptr);
    EXPECT_STREQ(srs.GetAuthorityCode(nullptr), "32615");
    // Pixel values: band 1 is red = channel 2 of the BGR image.
    GDALRasterBandH red = GDALGetRasterBand(ds, 1);
    uint8_t v = 0;
    ASSERT_EQ(GDALRasterIO(red, GF_Read, 100, 200, 1, 1, &v, 1, 1, GDT_Byte, 0, 0), CE_None);
    EXPECT_EQ(v, e.image.at<cv::Vec3b>(200, 100)[2]);
    GDALClose(ds);

    ds = GDALOpen(dir.Path("out/" + e.name + "_labels.tif").c_str(), GA_ReadOnly);
    ASSERT_NE(ds, nullptr);
    EXPECT_EQ(GDALGetRasterCount(ds), 1);
    GDALRasterBandH band = GDALGetRasterBand(ds, 1);
    EXPECT_EQ(GDALGetRasterDataType(band), GDT_Byte);
    int has_nodata = 0;
    EXPECT_EQ(GDALGetRasterNoDataValue(band, &has_nodata), 0.0);
    EXPECT_TRUE(has_nodata);
    GDALColorTableH table = GDALGetRasterColorTable(band);
    ASSERT_NE(table, nullptr);
    ASSERT_GE(GDALGetColorEntryCount(table), 8);
    const GDALColorEntry* road = GDALGetColorEntry(table, kTruthRoad);
    EXPECT_EQ(road->c1, 64);
    const GDALColorEntry* parking = GDALGetColorEntry(table, kTruthParking);
    EXPECT_EQ(parking->c1, 255);
    ASSERT_EQ(GDALRasterIO(band, GF_Read, 300, 400, 1, 1, &v, 1, 1, GDT_Byte, 0, 0), CE_None);
    EXPECT_EQ(v, e.labels.at<uint8_t>(400, 300));
    GDALClose(ds);
  }
}

TEST_F(WriteSceneTest, GeoJsonHasOneFeaturePerTruthItem) {
  testing::TempDir dir;
  WriteScene(*scene_, dir.path().string());
  raster::CrsTransform to_map(raster::Wgs84Wkt(), raster::WktFromEpsg(32615));
  for (const Epoch& e : scene_->epochs) {
    SCOPED_TRACE(e.name);
    struct Expect {
      std::string file;
      size_t count;
    };
    for (const Expect& x : {Expect{e.name + "_roads.geojson", e.roads.size()},
                            Expect{e.name + "_junctions.geojson", e.junctions.size()},
                            Expect{e.name + "_objects.geojson", e.objects.size()}}) {
      GDALDatasetH ds =
          GDALOpenEx(dir.Path(x.file).c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr);
      ASSERT_NE(ds, nullptr) << x.file;
      ASSERT_EQ(GDALDatasetGetLayerCount(ds), 1);
      OGRLayerH layer = GDALDatasetGetLayer(ds, 0);
      EXPECT_EQ(OGR_L_GetFeatureCount(layer, TRUE), static_cast<GIntBig>(x.count)) << x.file;
      GDALClose(ds);
    }
    // Junction coordinates: lon/lat geometry and the x_m/y_m properties.
    GDALDataset* ds =
        GDALDataset::Open(dir.Path(e.name + "_junctions.geojson").c_str(), GDAL_OF_VECTOR);
    ASSERT_NE(ds, nullptr);
    OGRLayer* layer = ds->GetLayer(0);
    int n = 0;
    for (auto& feature : *layer) {
      const int id = feature->GetFieldAsInteger("id");
      ASSERT_GE(id, 0);
      ASSERT_LT(id, static_cast<int>(e.junctions.size()));
      const TruthJunction& j = e.junctions[id];
      EXPECT_DOUBLE_EQ(feature->GetFieldAsDouble("x_m"), j.x_m);
      EXPECT_EQ(feature->GetFieldAsInteger("n_branches"),
                static_cast<int>(j.branch_azimuths_deg.size()));
      EXPECT_EQ(feature->GetFieldAsInteger("epsg"), 32615);
      EXPECT_STREQ(feature->GetFieldAsString("kind"), JunctionKindName(j.kind));
      const OGRPoint* p = feature->GetGeometryRef()->toPoint();
      EXPECT_LT(p->getX(), -90.0);  // UTM 15N is around 93 W
      EXPECT_GT(p->getY(), 30.0);
      double x = p->getX(), y = p->getY();
      to_map.Transform(&x, &y);
      EXPECT_NEAR(x, j.x_m, 1e-3);
      EXPECT_NEAR(y, j.y_m, 1e-3);
      ++n;
    }
    EXPECT_EQ(n, static_cast<int>(e.junctions.size()));
    GDALClose(ds);
  }
  const std::string json = ReadText(dir.Path("scene.json"));
  EXPECT_NE(json.find("\"year2\""), std::string::npos);
  EXPECT_NE(json.find(scene_->epochs[1].date), std::string::npos);
  EXPECT_NE(json.find("\"shift_x_m\""), std::string::npos);
  EXPECT_NE(json.find("\"year2_roads.geojson\""), std::string::npos);
  EXPECT_NE(json.find("\"seed\": 11"), std::string::npos);
}

TEST_F(WriteSceneTest, UnwritableFolderThrowsOutputError) {
  testing::TempDir dir;
  std::ofstream(dir.Path("blocker")) << "a file, not a folder";
  EXPECT_THROW(WriteScene(*scene_, dir.Path("blocker/out")), OutputError);
}

}  // namespace
}  // namespace survey::sim

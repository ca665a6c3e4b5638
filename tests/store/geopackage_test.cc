// The store is a valid GeoPackage 1.3 that GDAL reads and writes.
#include <gdal.h>
#include <gtest/gtest.h>
#include <ogrsf_frmts.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "survey/store/store.h"

#include "store/store_support.h"
#include "test_support.h"

namespace survey::store {
namespace {

constexpr const char* kPython = "/usr/bin/python3";
constexpr const char* kValidator =
    "/usr/lib/python3/dist-packages/osgeo_utils/samples/validate_gpkg.py";
constexpr const char* kOgrinfo = "/usr/bin/ogrinfo";

// Runs a command; returns its exit code and sets `output` to stdout+stderr.
int RunCommand(const std::string& command, std::string* output) {
  output->clear();
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) output->append(buffer, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A store with two surveys, a few tiles of features and a failed tile.
std::string WriteSampleStore(const testing::TempDir& tmp) {
  const std::string path = tmp.Path("sample.gpkg");
  Store store(path, OpenMode::kCreate);
  for (const char* name : {"2009", "2011"}) {
    const SurveyId survey = store.CreateSurvey(testing::SampleSurvey(name));
    for (int t = 0; t < 3; ++t) {
      std::vector<IntersectionRecord> xs =
          testing::RandomIntersections(20, -94.5 + 0.01 * t, 37.08, 400.0, 7 * t + 1);
      std::vector<RoadRecord> roads;
      for (int k = 0; k + 1 < 20; k += 2) {
        roads.push_back(testing::SampleRoad(xs[k].position, xs[k + 1].position));
        roads.back().ends = {IntersectionRef{k, 0}, IntersectionRef{k + 1, 0}};
      }
      store.WriteTile(survey, "t" + std::to_string(t), xs, roads);
    }
    store.RecordFailedTile(survey, "t9", "unreadable");
    store.FinishSurvey(survey);
  }
  return path;
}

TEST(GeoPackage, HeaderAndRegistration) {
  testing::TempDir tmp;
  const std::string path = WriteSampleStore(tmp);
  EXPECT_EQ(testing::QuerySql(path, "PRAGMA application_id"), "1196444487");
  EXPECT_EQ(testing::QuerySql(path, "PRAGMA user_version"), "10300");
  EXPECT_EQ(testing::QuerySql(path,
                              "SELECT COUNT(*) FROM gpkg_spatial_ref_sys WHERE srs_id IN "
                              "(-1, 0, 4326)"),
            "3");
  EXPECT_EQ(testing::QuerySql(path,
                              "SELECT COUNT(*) FROM gpkg_extensions WHERE extension_name "
                              "= 'survey_schema_version'"),
            "1");
  EXPECT_EQ(testing::QuerySql(path,
                              "SELECT COUNT(*) FROM layer_styles WHERE useAsDefault = 1 "
                              "AND f_table_name IN ('intersections', 'roads')"),
            "2");
  // The layers' extents are kept in gpkg_contents.
  EXPECT_NE(testing::QuerySql(path,
                              "SELECT min_x FROM gpkg_contents WHERE table_name = "
                              "'intersections'"),
            "");
}

TEST(GeoPackage, IntegrityAndRtreeChecks) {
  testing::TempDir tmp;
  const std::string path = WriteSampleStore(tmp);
  Store store(path, OpenMode::kReadOnly);
  EXPECT_TRUE(store.CheckIntegrity().empty());
  EXPECT_EQ(testing::QuerySql(path, "SELECT rtreecheck('rtree_intersections_geom')"), "ok");
  EXPECT_EQ(testing::QuerySql(path, "SELECT rtreecheck('rtree_roads_geom')"), "ok");
  EXPECT_EQ(testing::QuerySql(path, "SELECT COUNT(*) FROM rtree_intersections_geom"), "120");
}

TEST(GeoPackage, CheckIntegrityNoticesAnRtreeOutOfSync) {
  testing::TempDir tmp;
  const std::string path = WriteSampleStore(tmp);
  // What validate_gpkg.py does not notice: a box that no longer holds its
  // feature.
  testing::ExecSql(path,
                   "UPDATE rtree_intersections_geom SET minx = minx + 1, maxx = maxx + 1 "
                   "WHERE id = 3");
  Store store(path, OpenMode::kReadOnly);
  const std::vector<std::string> problems = store.CheckIntegrity();
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("feature 3 has no matching R-tree box"), std::string::npos)
      << problems[0];
}

TEST(GeoPackage, GdalValidatorAccepts) {
  if (!std::filesystem::exists(kPython) || !std::filesystem::exists(kValidator)) {
    GTEST_SKIP() << kValidator << " not found (install python3-gdal: tools/install_deps.sh)";
  }
  testing::TempDir tmp;
  const std::string path = WriteSampleStore(tmp);
  std::string output;
  // --extra also checks every value against its column type (DATE, DATETIME).
  const int rc =
      RunCommand(std::string(kPython) + " " + kValidator + " -k --extra " + path, &output);
  EXPECT_EQ(rc, 0) << output;
  EXPECT_EQ(output, "") << output;
}

TEST(GeoPackage, OgrinfoListsTheLayers) {
  if (!std::filesystem::exists(kOgrinfo)) {
    GTEST_SKIP() << kOgrinfo << " not found (install gdal-bin: tools/install_deps.sh)";
  }
  testing::TempDir tmp;
  const std::string path = WriteSampleStore(tmp);
  std::string output;
  ASSERT_EQ(RunCommand(std::string(kOgrinfo) + " -so -al " + path, &output), 0) << output;
  EXPECT_EQ(output.find("ERROR"), std::string::npos) << output;
  EXPECT_EQ(output.find("Warning"), std::string::npos) << output;
  EXPECT_NE(output.find("Layer name: intersections\n"), std::string::npos) << output;
  EXPECT_NE(output.find("Geometry: Point\nFeature Count: 120\n"), std::string::npos) << output;
  EXPECT_NE(output.find("Layer name: roads\n"), std::string::npos) << output;
  EXPECT_NE(output.find("Geometry: Line String\nFeature Count: 60\n"), std::string::npos) << output;
  EXPECT_NE(output.find("Layer name: surveys"), std::string::npos) << output;
  EXPECT_NE(output.find("branch_azimuths_deg: String"), std::string::npos) << output;
  EXPECT_NE(output.find("Extent: (-94.5"), std::string::npos) << output;
}

TEST(GeoPackage, ReadsAndChecksPointsGdalWrote) {
  testing::TempDir tmp;
  const std::string path = WriteSampleStore(tmp);
  {
    // GDAL writes points without an envelope in the blob header; our ST_*
    // functions and reader must parse the WKB.
    std::unique_ptr<GDALDataset> ds(
        GDALDataset::Open(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_UPDATE));
    ASSERT_TRUE(ds);
    OGRLayer* layer = ds->GetLayerByName("intersections");
    ASSERT_NE(layer, nullptr);
    OGRFeature feature(layer->GetLayerDefn());
    feature.SetField("survey_id", 1);
    feature.SetField("tile_id", 1);
    feature.SetField("lineage_id", 500);
    feature.SetField("persistence", 1);
    feature.SetField("height_m", 10.0);
    feature.SetField("ecef_x_m", 0.0);
    feature.SetField("ecef_y_m", 0.0);
    feature.SetField("ecef_z_m", 0.0);
    feature.SetField("n_branches", 0);
    feature.SetField("branch_azimuths_deg", "[]");
    feature.SetField("angle_gaps_deg", "[]");
    feature.SetField("branch_widths_m", "[]");
    OGRPoint point(-94.6, 37.2);
    feature.SetGeometry(&point);
    ASSERT_EQ(layer->CreateFeature(&feature), OGRERR_NONE);
  }
  const std::string header_flags = testing::QuerySql(
      path, "SELECT hex(substr(geom, 4, 1)) FROM intersections ORDER BY fid DESC LIMIT 1");
  EXPECT_EQ(header_flags, "01");  // little-endian, no envelope
  Store store(path, OpenMode::kReadWrite);
  EXPECT_TRUE(store.CheckIntegrity().empty());
  const auto found = store.QueryBox({-94.61, 37.19, -94.59, 37.21});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].position, (LonLat{-94.6, 37.2}));
  EXPECT_EQ(found[0].lineage_id, 500);
}

}  // namespace
}  // namespace survey::store

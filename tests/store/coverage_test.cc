// Tile coverage (schema version 5): written with its tile in one
// transaction, read back exactly, cells found by position; a malformed
// coverage rolls the whole tile back. Change rows replace those of the same
// diff.
#include <gtest/gtest.h>

#include "survey/store/store.h"
#include "survey/util/error.h"

#include "store/store_support.h"
#include "test_support.h"

namespace survey::store {
namespace {

using testing::SampleIntersection;
using testing::SampleSurvey;

TileCoverage SampleCoverage() {
  TileCoverage c;
  c.cols = 3;
  c.rows = 2;
  c.cell_m = 8.0;
  c.origin = {-94.5, 37.08};
  c.col_dlon_deg = 9e-5;  // ~8 m east
  c.col_dlat_deg = 1e-6;  // slightly rotated
  c.row_dlon_deg = 1e-6;
  c.row_dlat_deg = -7.2e-5;  // ~8 m south
  c.usable_pct = {100, 100, 0, 50, 100, 100};
  c.road_pct = {0, 40, 0, 10, 100, 0};
  return c;
}

TEST(Coverage, WrittenWithTheTileAndReadBack) {
  testing::TempDir tmp;
  Store store(tmp.Path("s.gpkg"), OpenMode::kCreate);
  const SurveyId survey = store.CreateSurvey(SampleSurvey("a"));
  const TileCoverage in = SampleCoverage();
  const WriteTileResult w =
      store.WriteTile(survey, "t0", {SampleIntersection(-94.5, 37.08, 3)}, {}, &in);
  const std::vector<TileCoverage> out = store.Coverage(survey);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].tile_id, w.tile_id);
  EXPECT_EQ(out[0].survey_id, survey);
  EXPECT_EQ(out[0].usable_pct, in.usable_pct);
  EXPECT_EQ(out[0].road_pct, in.road_pct);
  EXPECT_EQ(out[0].col_dlat_deg, in.col_dlat_deg);
  EXPECT_LT(out[0].box.lon_min_deg, -94.5);
  EXPECT_GT(out[0].box.lon_max_deg, -94.5 + 2 * 9e-5);
  // Cell (2, 1) by its centre, and nothing outside the grid.
  int col = -1, row = -1;
  const LonLat centre{-94.5 + 2 * 9e-5 + 1e-6, 37.08 + 2e-6 - 7.2e-5};
  ASSERT_TRUE(out[0].CellOf(centre, &col, &row));
  EXPECT_EQ(col, 2);
  EXPECT_EQ(row, 1);
  EXPECT_FALSE(out[0].CellOf({-94.49, 37.08}, &col, &row));
  // A tile without coverage writes none.
  store.WriteTile(survey, "t1", {}, {});
  EXPECT_EQ(store.Coverage(survey).size(), 1u);
}

TEST(Coverage, MalformedCoverageWritesNothingOfTheTile) {
  testing::TempDir tmp;
  Store store(tmp.Path("s.gpkg"), OpenMode::kCreate);
  const SurveyId survey = store.CreateSurvey(SampleSurvey("a"));
  TileCoverage bad = SampleCoverage();
  bad.road_pct.pop_back();
  EXPECT_THROW(store.WriteTile(survey, "t0", {SampleIntersection(-94.5, 37.08, 3)}, {}, &bad),
               CheckError);
  EXPECT_TRUE(store.Intersections(survey).empty());
  EXPECT_TRUE(store.TileLog(survey).empty());
  EXPECT_TRUE(store.Coverage(survey).empty());
}

TEST(Coverage, ChangeRowsReplaceThoseOfTheSameDiff) {
  testing::TempDir tmp;
  const std::string path = tmp.Path("s.gpkg");
  {
    Store store(path, OpenMode::kCreate);
    ChangeRow point;
    point.geometry = {{-94.5, 37.08}};
    point.kind = "removed";
    point.from_id = 7;
    ChangeRow line;
    line.road = true;
    line.geometry = {{-94.5, 37.08}, {-94.4, 37.09}};
    line.kind = "added";
    line.to_id = 3;
    store.WriteChanges("", "a", "b", {point, line, line});
    store.WriteChanges("", "a", "b", {point, line});
    store.WriteChanges("", "a", "c", {line});
    ChangeRow wrong = line;
    wrong.geometry.pop_back();  // a line of one point
    EXPECT_THROW(store.WriteChanges("", "a", "b", {wrong}), CheckError);
    EXPECT_TRUE(store.CheckIntegrity().empty());
  }
  EXPECT_EQ(testing::QuerySql(path, "SELECT COUNT(*) FROM change_roads WHERE to_survey = 'b'"),
            "1");
  EXPECT_EQ(testing::QuerySql(path, "SELECT COUNT(*) FROM change_roads"), "2");
  EXPECT_EQ(testing::QuerySql(path, "SELECT kind FROM change_intersections"), "removed");
  EXPECT_EQ(testing::QuerySql(path, "SELECT COUNT(*) FROM rtree_change_roads_geom"), "2");
}

}  // namespace
}  // namespace survey::store

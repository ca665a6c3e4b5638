// Writing and reading back surveys, tiles, features and lineages.
#include "survey/store/store.h"

#include <GeographicLib/Geocentric.hpp>
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <random>

#include "survey/util/error.h"

#include "store/store_support.h"
#include "test_support.h"

namespace survey::store {
namespace {

using testing::SampleIntersection;
using testing::SampleRoad;
using testing::SampleSurvey;

TEST(Store, SurveyRoundTrip) {
  testing::TempDir tmp;
  Store store(tmp.Path("s.gpkg"), OpenMode::kCreate);
  const SurveyRecord in = SampleSurvey("joplin-2009");
  const SurveyId id = store.CreateSurvey(in);
  EXPECT_GT(id, 0);
  const std::optional<SurveyRecord> out = store.FindSurvey("joplin-2009");
  ASSERT_TRUE(out);
  EXPECT_EQ(out->id, id);
  EXPECT_EQ(out->acquisition_date, in.acquisition_date);
  EXPECT_EQ(out->sensor, in.sensor);
  EXPECT_EQ(out->source_files, in.source_files);
  EXPECT_EQ(out->gsd_m, in.gsd_m);
  EXPECT_EQ(out->crs_wkt, in.crs_wkt);
  EXPECT_EQ(out->extraction_parameters_json, in.extraction_parameters_json);
  EXPECT_EQ(out->model_hash, in.model_hash);
  EXPECT_EQ(out->software_version, in.software_version);
  EXPECT_EQ(out->status, SurveyStatus::kIngesting);
  EXPECT_EQ(out->created_utc.size(), 24u) << out->created_utc;  // YYYY-MM-DDTHH:MM:SS.SSSZ
  EXPECT_TRUE(out->completed_utc.empty());
  store.FinishSurvey(id);
  EXPECT_EQ(store.FindSurvey("joplin-2009")->status, SurveyStatus::kComplete);
  EXPECT_FALSE(store.FindSurvey("joplin-2011"));
}

TEST(Store, DuplicateSurveyNameRefused) {
  testing::TempDir tmp;
  Store store(tmp.Path("s.gpkg"), OpenMode::kCreate);
  store.CreateSurvey(SampleSurvey("y2009"));
  try {
    store.CreateSurvey(SampleSurvey("y2009"));
    FAIL() << "duplicate accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a survey named 'y2009' already exists"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(store.Surveys().size(), 1u);
}

TEST(Store, InvalidSurveyRefused) {
  testing::TempDir tmp;
  Store store(tmp.Path("s.gpkg"), OpenMode::kCreate);
  SurveyRecord bad = SampleSurvey("x");
  bad.acquisition_date = "12/05/2009";
  EXPECT_THROW(store.CreateSurvey(bad), CheckError);
  bad = SampleSurvey("x");
  bad.extraction_parameters_json = "{not json";
  EXPECT_THROW(store.CreateSurvey(bad), CheckError);
  EXPECT_TRUE(store.Surveys().empty());
}

TEST(Store, FeatureRoundTrip) {
  testing::TempDir tmp;
  const std::string path = tmp.Path("s.gpkg");
  std::vector<IntersectionRecord> xs = {SampleIntersection(-94.51, 37.08, 4),
                                        SampleIntersection(-94.50, 37.09, 3, 0.0)};
  xs[1].lineage_id = 77;  // inherited from an earlier survey
  xs[1].persistence = 2;
  std::vector<RoadRecord> roads = {SampleRoad(xs[0].position, xs[1].position)};
  roads[0].ends[0].tile_index = 0;
  roads[0].ends[1].tile_index = 1;
  RoadRecord dead_end = SampleRoad(xs[1].position, {-94.49, 37.095});
  dead_end.spline = SplineRecord();  // no spline: NULL
  dead_end.ends[0].tile_index = 1;
  roads.push_back(dead_end);
  SurveyId survey = 0;
  WriteTileResult written;
  {
    Store store(path, OpenMode::kCreate);
    survey = store.CreateSurvey(SampleSurvey("a"));
    written = store.WriteTile(survey, "r0c0", xs, roads);
    ASSERT_EQ(written.intersection_ids.size(), 2u);
    ASSERT_EQ(written.road_ids.size(), 2u);
  }
  Store store(path, OpenMode::kReadOnly);
  const std::vector<IntersectionRecord> got = store.Intersections(survey);
  ASSERT_EQ(got.size(), xs.size());
  for (size_t k = 0; k < xs.size(); ++k) {
    EXPECT_EQ(got[k].id, written.intersection_ids[k]);
    EXPECT_EQ(got[k].survey_id, survey);
    EXPECT_EQ(got[k].tile_id, written.tile_id);
    EXPECT_EQ(got[k].position, xs[k].position);
    EXPECT_EQ(got[k].height_m, xs[k].height_m);
    // JSON text arrays read back bit-exactly (shortest round-trip format).
    EXPECT_EQ(got[k].branch_azimuths_deg, xs[k].branch_azimuths_deg);
    EXPECT_EQ(got[k].angle_gaps_deg, xs[k].angle_gaps_deg);
    EXPECT_EQ(got[k].branch_widths_m, xs[k].branch_widths_m);
    double ecef[3];
    GeographicLib::Geocentric::WGS84().Forward(
        xs[k].position.lat_deg, xs[k].position.lon_deg, xs[k].height_m, ecef[0], ecef[1], ecef[2]);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(got[k].ecef_m[i], ecef[i]);
  }
  EXPECT_EQ(got[0].lineage_id, got[0].id);  // a new lineage takes the feature's id
  EXPECT_EQ(got[0].persistence, 1);
  EXPECT_EQ(got[1].lineage_id, 77);
  EXPECT_EQ(got[1].persistence, 2);

  const std::vector<RoadRecord> got_roads = store.Roads(survey);
  ASSERT_EQ(got_roads.size(), 2u);
  const RoadRecord& r = got_roads[0];
  EXPECT_EQ(r.id, written.road_ids[0]);
  EXPECT_EQ(r.polyline, roads[0].polyline);
  EXPECT_EQ(r.width_m, roads[0].width_m);
  EXPECT_EQ(r.length_m, roads[0].length_m);
  EXPECT_EQ(r.spline.degree, 3);
  EXPECT_EQ(r.spline.origin, roads[0].spline.origin);
  EXPECT_EQ(r.spline.origin_height_m, roads[0].spline.origin_height_m);
  EXPECT_EQ(r.spline.knots_m, roads[0].spline.knots_m);
  EXPECT_EQ(r.spline.control_en_m, roads[0].spline.control_en_m);
  EXPECT_EQ(r.ends[0].stored_id, written.intersection_ids[0]);
  EXPECT_EQ(r.ends[1].stored_id, written.intersection_ids[1]);
  EXPECT_TRUE(got_roads[1].spline.control_en_m.empty());
  EXPECT_EQ(got_roads[1].ends[0].stored_id, written.intersection_ids[1]);
  EXPECT_TRUE(got_roads[1].ends[1].empty());
}

// A tile's intersections get their ids along a Hilbert curve over the tile,
// whatever the input order: consecutive ids are grid neighbours, and every
// input still maps to its own id (and road end).
TEST(Store, IntersectionIdsFollowTheGround) {
  testing::TempDir tmp;
  Store store(tmp.Path("s.gpkg"), OpenMode::kCreate);
  const SurveyId survey = store.CreateSurvey(SampleSurvey("a"));
  constexpr int kSide = 8;  // 8 x 8 grid, 1e-4 deg apart (9-11 m)
  std::vector<IntersectionRecord> xs;
  for (int row = 0; row < kSide; ++row) {
    for (int col = 0; col < kSide; ++col) {
      xs.push_back(SampleIntersection(-94.5 + col * 1e-4, 37.08 + row * 1e-4));
    }
  }
  std::shuffle(xs.begin(), xs.end(), std::mt19937(5));
  std::vector<RoadRecord> roads = {SampleRoad(xs[3].position, xs[40].position)};
  roads[0].ends[0].tile_index = 3;
  roads[0].ends[1].tile_index = 40;
  const WriteTileResult written = store.WriteTile(survey, "t0", xs, roads);
  ASSERT_EQ(written.intersection_ids.size(), xs.size());
  std::map<IntersectionId, LonLat> by_id;
  for (const IntersectionRecord& x : store.Intersections(survey)) by_id[x.id] = x.position;
  for (size_t k = 0; k < xs.size(); ++k) {
    EXPECT_EQ(by_id.at(written.intersection_ids[k]), xs[k].position) << k;
  }
  const RoadRecord road = store.Roads(survey).at(0);
  EXPECT_EQ(road.ends[0].stored_id, written.intersection_ids[3]);
  EXPECT_EQ(road.ends[1].stored_id, written.intersection_ids[40]);
  // Grid cell of each position, in id order.
  std::vector<std::pair<int, int>> cells;
  for (const auto& [id, p] : by_id) {
    cells.emplace_back(static_cast<int>(std::lround((p.lon_deg + 94.5) / 1e-4)),
                       static_cast<int>(std::lround((p.lat_deg - 37.08) / 1e-4)));
  }
  ASSERT_EQ(cells.size(), static_cast<size_t>(kSide * kSide));
  EXPECT_EQ(by_id.rbegin()->first - by_id.begin()->first, kSide * kSide - 1);  // dense ids
  for (size_t k = 1; k < cells.size(); ++k) {
    const int step = std::abs(cells[k].first - cells[k - 1].first) +
                     std::abs(cells[k].second - cells[k - 1].second);
    EXPECT_EQ(step, 1) << "ids " << k - 1 << " and " << k << " are not neighbours";
  }
}

TEST(Store, RoadEndsMayReferToStoredIntersections) {
  testing::TempDir tmp;
  Store store(tmp.Path("s.gpkg"), OpenMode::kCreate);
  const SurveyId survey = store.CreateSurvey(SampleSurvey("a"));
  const auto first = store.WriteTile(survey, "t0", {SampleIntersection(10.0, 50.0)}, {});
  RoadRecord road = SampleRoad({10.0, 50.0}, {10.001, 50.0});
  road.ends[0].stored_id = first.intersection_ids[0];
  store.WriteTile(survey, "t1", {}, {road});
  EXPECT_EQ(store.Roads(survey).at(0).ends[0].stored_id, first.intersection_ids[0]);
}

TEST(Store, TileLogAndResume) {
  testing::TempDir tmp;
  const std::string path = tmp.Path("s.gpkg");
  {
    Store store(path, OpenMode::kCreate);
    const SurveyId survey = store.CreateSurvey(SampleSurvey("a"));
    store.WriteTile(survey, "t0", {SampleIntersection(10.0, 50.0)}, {});
    store.RecordFailedTile(survey, "t1", "unreadable window");
    store.WriteTile(survey, "t2", {}, {});
  }
  Store store(path, OpenMode::kReadWrite);
  const SurveyId survey = store.FindSurvey("a")->id;
  EXPECT_EQ(store.CompletedTiles(survey), (std::set<std::string>{"t0", "t2"}));
  std::vector<TileLogEntry> log = store.TileLog(survey);
  ASSERT_EQ(log.size(), 3u);
  EXPECT_EQ(log[0].n_intersections, 1);
  EXPECT_EQ(log[1].status, TileStatus::kFailed);
  EXPECT_EQ(log[1].error_message, "unreadable window");
  // A done tile is never written twice; a failed one may be redone.
  EXPECT_THROW(store.WriteTile(survey, "t0", {SampleIntersection(10.0, 50.0)}, {}), CheckError);
  store.WriteTile(survey, "t1", {SampleIntersection(10.1, 50.0)}, {});
  EXPECT_EQ(store.CompletedTiles(survey).size(), 3u);
  EXPECT_EQ(store.Intersections(survey).size(), 2u);
  store.FinishSurvey(survey);
  EXPECT_THROW(store.WriteTile(survey, "t3", {}, {}), CheckError);
}

TEST(Store, FailureMidTileLeavesNothingOfIt) {
  testing::TempDir tmp;
  const std::string path = tmp.Path("s.gpkg");
  Store store(path, OpenMode::kCreate);
  const SurveyId survey = store.CreateSurvey(SampleSurvey("a"));
  store.WriteTile(survey, "t0", {SampleIntersection(10.0, 50.0)}, {});
  // Intersections and the first road go in before the bad end reference
  // (an id no intersection has) fails on its foreign key.
  std::vector<RoadRecord> roads = {SampleRoad({10.0, 50.0}, {10.01, 50.0}),
                                   SampleRoad({10.0, 50.0}, {10.02, 50.0})};
  roads[1].ends[1].stored_id = 999999;
  EXPECT_THROW(
      store.WriteTile(
          survey, "t1", {SampleIntersection(10.01, 50.0), SampleIntersection(10.02, 50.0)}, roads),
      CheckError);
  EXPECT_EQ(store.Intersections(survey).size(), 1u);
  EXPECT_TRUE(store.Roads(survey).empty());
  EXPECT_EQ(store.CompletedTiles(survey), (std::set<std::string>{"t0"}));
  EXPECT_EQ(testing::QuerySql(path, "SELECT COUNT(*) FROM road_intersections"), "0");
  EXPECT_EQ(testing::QuerySql(path, "SELECT COUNT(*) FROM rtree_intersections_geom"), "1");
  EXPECT_TRUE(store.CheckIntegrity().empty());
  // The store goes on working, and the tile can be written properly.
  roads[1].ends[1].stored_id = 0;
  store.WriteTile(survey, "t1", {SampleIntersection(10.01, 50.0)}, roads);
  EXPECT_EQ(store.Roads(survey).size(), 2u);
}

TEST(Store, InvalidRecordsRefused) {
  testing::TempDir tmp;
  Store store(tmp.Path("s.gpkg"), OpenMode::kCreate);
  const SurveyId survey = store.CreateSurvey(SampleSurvey("a"));
  IntersectionRecord x = SampleIntersection(10.0, 50.0);
  x.branch_azimuths_deg[0] = 360.0;
  EXPECT_THROW(store.WriteTile(survey, "t", {x}, {}), CheckError);
  x = SampleIntersection(10.0, 50.0);
  x.branch_widths_m.pop_back();
  EXPECT_THROW(store.WriteTile(survey, "t", {x}, {}), CheckError);
  RoadRecord r = SampleRoad({10.0, 50.0}, {10.01, 50.0});
  r.ends[0].tile_index = 0;  // the tile has no intersections
  EXPECT_THROW(store.WriteTile(survey, "t", {}, {r}), CheckError);
  r = SampleRoad({10.0, 50.0}, {10.01, 50.0});
  r.spline.knots_m.pop_back();
  EXPECT_THROW(store.WriteTile(survey, "t", {}, {r}), CheckError);
  EXPECT_THROW(store.WriteTile(survey + 1, "t", {}, {}), CheckError);
  EXPECT_TRUE(store.TileLog(survey).empty());
}

// Found by tests/fuzz/spline_blob: the spline decoders took blobs that
// CheckRoad never lets a writer store (a NaN knot, decreasing knots, degree
// 0); a reader must refuse them as malformed, naming the road's spline.
// Runs `sql` through GDAL's GeoPackage driver, which has the ST_ functions
// the R-tree triggers call (plain sqlite3 has not).
void ExecGeoPackageSql(const std::string& path, const std::string& sql) {
  std::unique_ptr<GDALDataset> ds(
      GDALDataset::Open(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_UPDATE, nullptr, nullptr, nullptr));
  ASSERT_TRUE(ds) << path;
  CPLErrorReset();
  ds->ExecuteSQL(sql.c_str(), nullptr, nullptr);
  ASSERT_EQ(CPLGetLastErrorType(), CE_None) << CPLGetLastErrorMsg() << " in " << sql;
}

TEST(Store, SplineBlobsBreakingTheRecordRulesRefused) {
  testing::TempDir tmp;
  const std::string path = tmp.Path("s.gpkg");
  SurveyId survey = 0;
  {
    Store store(path, OpenMode::kCreate);
    survey = store.CreateSurvey(SampleSurvey("a"));
    store.WriteTile(survey, "t", {}, {SampleRoad({10.0, 50.0}, {10.01, 50.0})});
  }
  // Format 1, degree, knot count, control count; origin (10, 50, 290 m);
  // the knots; control points (0, 0) and (25, 0).
  const std::string origin = "000000000000244000000000000049400000000000207240";
  const std::string controls = "0000000000000000000000000000000000000000000039400000000000000000";
  const std::string blobs[] = {
      // degree 1, knots (0, 0, NaN, 25)
      "01010400000002000000" + origin +
          "00000000000000000000000000000000000000000000F87F0000000000003940" + controls,
      // degree 1, knots (0, 0, 25, 20)
      "01010400000002000000" + origin +
          "0000000000000000000000000000000000000000000039400000000000003440" + controls,
      // degree 0, knots (0, 25)
      "01000200000002000000" + origin + "00000000000000000000000000003940" + controls,
  };
  {
    // The first blob as written here reads (so the layout above is right)
    // once its NaN is a 12.5.
    std::string good = blobs[0];
    good.replace(20 + 48 + 32, 16, "0000000000002940");
    ExecGeoPackageSql(path, "UPDATE roads SET spline = X'" + good + "'");
    Store store(path, OpenMode::kReadOnly);
    EXPECT_EQ(store.Roads(survey).at(0).spline.knots_m, (std::vector<double>{0, 0, 12.5, 25}));
  }
  for (const std::string& blob : blobs) {
    SCOPED_TRACE(blob);
    ExecGeoPackageSql(path, "UPDATE roads SET spline = X'" + blob + "'");
    Store store(path, OpenMode::kReadOnly);
    try {
      store.Roads(survey);
      ADD_FAILURE() << "read a malformed spline";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("spline"), std::string::npos) << e.what();
    }
  }
}

TEST(Store, LineageUpdates) {
  testing::TempDir tmp;
  Store store(tmp.Path("s.gpkg"), OpenMode::kCreate);
  const SurveyId a = store.CreateSurvey(SampleSurvey("2009"));
  const auto old_tile = store.WriteTile(a, "t", {SampleIntersection(10.0, 50.0)}, {});
  const SurveyId b = store.CreateSurvey(SampleSurvey("2011"));
  const auto new_tile = store.WriteTile(
      b, "t", {SampleIntersection(10.00001, 50.0)}, {SampleRoad({10.0, 50.0}, {10.01, 50.0})});
  const IntersectionId old_id = old_tile.intersection_ids[0];
  store.UpdateIntersectionLineages({{new_tile.intersection_ids[0], old_id, 2}});
  const IntersectionRecord x = store.Intersections(b).at(0);
  EXPECT_EQ(x.lineage_id, old_id);
  EXPECT_EQ(x.persistence, 2);
  store.UpdateRoadLineages({{new_tile.road_ids[0], 5, 3}});
  EXPECT_EQ(store.Roads(b).at(0).lineage_id, 5);
  // One bad update rolls back the whole batch.
  EXPECT_THROW(store.UpdateIntersectionLineages({{old_id, 9, 1}, {424242, 9, 1}}), CheckError);
  EXPECT_EQ(store.Intersections(a).at(0).lineage_id, old_id);
}

// The lineage updates of a match and its alignment row are one transaction:
// a failure in either leaves neither.
TEST(Store, RecordAlignmentIsOneTransaction) {
  testing::TempDir tmp;
  Store store(tmp.Path("s.gpkg"), OpenMode::kCreate);
  const SurveyId a = store.CreateSurvey(SampleSurvey("2009"));
  const IntersectionId old_id =
      store.WriteTile(a, "t0", {SampleIntersection(10.0, 50.0)}, {}).intersection_ids[0];
  const SurveyId b = store.CreateSurvey(SampleSurvey("2011"));
  const IntersectionId new_id =
      store.WriteTile(b, "t0", {SampleIntersection(10.0, 50.0)}, {}).intersection_ids[0];
  EXPECT_FALSE(store.Alignment(b));

  AlignmentRecord alignment;
  alignment.survey_id = b;
  alignment.offset_east_m = 1.25;
  alignment.offset_north_m = -0.5;
  alignment.pairs = 1;
  alignment.matched = 1;
  alignment.reference_intersections = 1;
  // An unknown feature in the updates: the alignment is not written either.
  EXPECT_THROW(store.RecordAlignment(alignment, {{new_id, old_id, 2}, {9999, old_id, 2}}),
               CheckError);
  EXPECT_FALSE(store.Alignment(b));
  EXPECT_EQ(store.Intersections(b)[0].persistence, 1);
  // An unknown survey: the updates are not applied.
  AlignmentRecord unknown = alignment;
  unknown.survey_id = 77;
  EXPECT_THROW(store.RecordAlignment(unknown, {{new_id, old_id, 2}}), CheckError);
  EXPECT_EQ(store.Intersections(b)[0].persistence, 1);

  store.RecordAlignment(alignment, {{new_id, old_id, 2}});
  const std::optional<AlignmentRecord> got = store.Alignment(b);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->survey_id, b);
  EXPECT_EQ(got->offset_east_m, 1.25);
  EXPECT_EQ(got->offset_north_m, -0.5);
  EXPECT_EQ(got->pairs, 1);
  EXPECT_EQ(got->matched, 1);
  EXPECT_EQ(got->reference_intersections, 1);
  EXPECT_EQ(store.Intersections(b)[0].lineage_id, old_id);
  EXPECT_EQ(store.Intersections(b)[0].persistence, 2);
  // A second record replaces the first.
  alignment.pairs = 0;
  store.RecordAlignment(alignment);
  EXPECT_EQ(store.Alignment(b)->pairs, 0);
  EXPECT_FALSE(store.Alignment(a));
}

TEST(Store, Info) {
  testing::TempDir tmp;
  Store store(tmp.Path("s.gpkg"), OpenMode::kCreate);
  EXPECT_FALSE(store.Info().extent);
  const SurveyId a = store.CreateSurvey(SampleSurvey("2009"));
  store.WriteTile(a,
                  "t0",
                  {SampleIntersection(10.0, 50.0), SampleIntersection(10.2, 50.1)},
                  {SampleRoad({9.9, 49.9}, {10.0, 50.0})});
  store.RecordFailedTile(a, "t1", "bad");
  const SurveyId b = store.CreateSurvey(SampleSurvey("2011"));
  IntersectionRecord continuing = SampleIntersection(10.1, 50.05);
  continuing.lineage_id = 1;
  continuing.persistence = 2;
  store.WriteTile(b, "t0", {continuing, SampleIntersection(10.15, 50.05)}, {});
  const StoreInfo info = store.Info();
  EXPECT_EQ(info.schema_version, store.schema_version());
  ASSERT_EQ(info.surveys.size(), 2u);
  ASSERT_EQ(info.counts.size(), 2u);
  EXPECT_EQ(info.counts[0].intersections, 2);
  EXPECT_EQ(info.counts[0].roads, 1);
  EXPECT_EQ(info.counts[0].tiles_done, 1);
  EXPECT_EQ(info.counts[0].tiles_failed, 1);
  EXPECT_EQ(info.counts[0].intersections_continuing, 0);
  EXPECT_EQ(info.counts[1].intersections, 2);
  EXPECT_EQ(info.counts[1].intersections_continuing, 1);
  EXPECT_EQ(info.counts[1].roads, 0);
  EXPECT_EQ(info.intersections, 4);
  EXPECT_EQ(info.roads, 1);
  ASSERT_TRUE(info.extent);
  EXPECT_EQ(info.extent->lon_min_deg, 9.9);
  EXPECT_EQ(info.extent->lat_min_deg, 49.9);
  EXPECT_EQ(info.extent->lon_max_deg, 10.2);
  EXPECT_EQ(info.extent->lat_max_deg, 50.1);
}

// A copy holds the committed content (also what is still in the WAL), opens
// for writing and refuses an existing target.
TEST(Store, CopyTo) {
  testing::TempDir tmp;
  Store store(tmp.Path("s.gpkg"), OpenMode::kCreate);
  const SurveyId a = store.CreateSurvey(SampleSurvey("2009"));
  store.WriteTile(a,
                  "t0",
                  {SampleIntersection(10.0, 50.0), SampleIntersection(10.2, 50.1)},
                  {SampleRoad({9.9, 49.9}, {10.0, 50.0})});
  ASSERT_GT(std::filesystem::file_size(tmp.Path("s.gpkg-wal")), 0u);
  store.CopyTo(tmp.Path("copy.gpkg"));
  EXPECT_THROW(store.CopyTo(tmp.Path("copy.gpkg")), OutputError);
  Store copy(tmp.Path("copy.gpkg"), OpenMode::kReadWrite);
  EXPECT_TRUE(copy.CheckIntegrity().empty());
  EXPECT_EQ(copy.Intersections(a).size(), 2u);
  EXPECT_EQ(copy.Roads(a).size(), 1u);
  EXPECT_EQ(copy.CompletedTiles(a), std::set<std::string>{"t0"});
  copy.WriteTile(a, "t1", {SampleIntersection(10.1, 50.0)}, {});
  EXPECT_EQ(copy.Intersections(a).size(), 3u);
  EXPECT_EQ(store.Intersections(a).size(), 2u);
}

}  // namespace
}  // namespace survey::store

// survey ship's library side (export/ship.h) and the aircraft's open path
// (store/ship_file.h) on a synthetic two-survey street grid.
#include "survey/export/ship.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "survey/store/ship_file.h"
#include "survey/store/store.h"
#include "survey/util/error.h"
#include "survey/util/sha256.h"

#include "cli_support.h"
#include "export/ship_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

using exports::ShipOptions;
using exports::ShipRegion;
using store::LonLat;

class ShipTest : public GridStoreTest {
 protected:
  // A corridor along the grid's diagonal, 150 m either side.
  ShipOptions Corridor(const std::string& output) const {
    ShipOptions o;
    o.store_path = store_;
    o.output = output;
    o.latest = true;
    o.region.kind = ShipRegion::Kind::kCorridor;
    o.region.tracks = {{GridPoint(1, 1), GridPoint(6, 5), GridPoint(10, 10)}};
    o.region.buffer_m = 150.0;
    return o;
  }

  ShipOptions Box(const std::string& output, double i0, double j0, double i1, double j1) const {
    ShipOptions o;
    o.store_path = store_;
    o.output = output;
    o.latest = true;
    const LonLat a = GridPoint(i0, j0), b = GridPoint(i1, j1);
    o.region.box = {a.lon_deg, a.lat_deg, b.lon_deg, b.lat_deg};
    return o;
  }
};

void ExpectSameIntersections(const std::vector<store::IntersectionRecord>& ship,
                             const std::vector<store::IntersectionRecord>& full) {
  ASSERT_EQ(ship.size(), full.size());
  for (size_t k = 0; k < ship.size(); ++k) {
    const auto& s = ship[k];
    const auto& f = full[k];
    EXPECT_EQ(s.id, f.id);
    EXPECT_EQ(s.survey_id, f.survey_id);
    EXPECT_EQ(s.lineage_id, f.lineage_id);
    EXPECT_EQ(s.persistence, f.persistence);
    EXPECT_EQ(s.position, f.position);  // exact
    EXPECT_NEAR(s.height_m, f.height_m, 0.0005);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.ecef_m[c], f.ecef_m[c], 0.001);
    ASSERT_EQ(s.n_branches(), f.n_branches());
    for (int b = 0; b < s.n_branches(); ++b) {
      EXPECT_NEAR(s.branch_azimuths_deg[b], f.branch_azimuths_deg[b], 0.005 + 1e-9);
      EXPECT_NEAR(s.angle_gaps_deg[b], f.angle_gaps_deg[b], 0.01 + 1e-9);
      EXPECT_NEAR(s.branch_widths_m[b], f.branch_widths_m[b], 0.005 + 1e-9);
    }
  }
}

TEST_F(ShipTest, CorridorOpensThroughTheAircraftPathAndMatchesTheStore) {
  const std::string ship = tmp_.Path("corridor.gpkg");
  const exports::ShipSummary summary = exports::Ship(Corridor(ship));
  ASSERT_FALSE(summary.interrupted);
  EXPECT_EQ(testing::TemporariesOf(ship), 0);
  EXPECT_TRUE(std::filesystem::exists(store::ShipManifestPath(ship)));
  EXPECT_GT(summary.region_intersections, 20);
  EXPECT_LT(summary.region_intersections, kGrid * kGrid);

  store::ShipManifest manifest;
  store::Store shipped = store::OpenShipFile(ship, &manifest);
  EXPECT_TRUE(shipped.is_ship_file());
  EXPECT_EQ(shipped.ship_format_version(), store::kShipFormatVersion);
  EXPECT_EQ(manifest.sha256, Sha256OfFile(ship));
  EXPECT_EQ(manifest.size_bytes, static_cast<int64_t>(std::filesystem::file_size(ship)));
  ASSERT_EQ(manifest.surveys.size(), 1u);
  EXPECT_EQ(manifest.surveys[0].name, "year2");

  const store::Store full(store_, store::OpenMode::kReadOnly);
  const store::SurveyId year2 = full.FindSurvey("year2")->id;
  // Ellipses along the track, inside the corridor: the same features.
  const std::vector<LonLat> centres = {GridPoint(1.5, 1.4),
                                       GridPoint(4, 3.4),
                                       GridPoint(6, 5),
                                       GridPoint(8, 7.5),
                                       GridPoint(9.7, 9.6)};
  int hits = 0;
  for (const LonLat& c : centres) {
    store::UncertaintyEllipse e;
    e.centre = c;
    e.covariance_en_m2 = Eigen::Matrix2d::Identity() * (100.0 / 3.0) * (100.0 / 3.0);
    const auto s = shipped.QueryEllipse(e);
    const auto f = full.QueryEllipse(e, year2);
    ExpectSameIntersections(s, f);
    hits += static_cast<int>(f.size());
  }
  EXPECT_GT(hits, 5);
  // Roads in a box well inside the corridor.
  const LonLat a = GridPoint(5.2, 4.2), b = GridPoint(6.3, 5.6);
  const store::LonLatBox box{a.lon_deg, a.lat_deg, b.lon_deg, b.lat_deg};
  const auto ship_roads = shipped.QueryRoadsBox(box);
  const auto full_roads = full.QueryRoadsBox(box, year2);
  ASSERT_EQ(ship_roads.size(), full_roads.size());
  ASSERT_GT(full_roads.size(), 2u);
  for (size_t k = 0; k < ship_roads.size(); ++k) {
    const auto& s = ship_roads[k];
    const auto& f = full_roads[k];
    EXPECT_EQ(s.id, f.id);
    EXPECT_NEAR(s.width_m, f.width_m, 0.005);
    EXPECT_NEAR(s.length_m, f.length_m, 0.005);
    EXPECT_EQ(s.ends[0].stored_id, f.ends[0].stored_id);
    EXPECT_EQ(s.ends[1].stored_id, f.ends[1].stored_id);
    // Straight roads simplify to their ends, exactly.
    ASSERT_EQ(s.polyline.size(), 2u);
    EXPECT_EQ(s.polyline.front(), f.polyline.front());
    EXPECT_EQ(s.polyline.back(), f.polyline.back());
    EXPECT_EQ(s.spline.degree, f.spline.degree);
    EXPECT_EQ(s.spline.origin, f.spline.origin);
    ASSERT_EQ(s.spline.knots_m.size(), f.spline.knots_m.size());
    for (size_t i = 0; i < s.spline.knots_m.size(); ++i) {
      EXPECT_NEAR(s.spline.knots_m[i], f.spline.knots_m[i], 1e-4);
    }
    ASSERT_EQ(s.spline.control_en_m.size(), f.spline.control_en_m.size());
    for (size_t i = 0; i < s.spline.control_en_m.size(); ++i) {
      EXPECT_NEAR(s.spline.control_en_m[i][0], f.spline.control_en_m[i][0], 1e-4);
      EXPECT_NEAR(s.spline.control_en_m[i][1], f.spline.control_en_m[i][1], 1e-4);
    }
  }
  // Connectivity stays inside the file: every road end is shipped.
  std::set<store::IntersectionId> ids;
  for (const auto& x : shipped.Intersections(year2)) ids.insert(x.id);
  EXPECT_EQ(static_cast<int64_t>(ids.size()), manifest.intersections);
  int64_t ends = 0;
  for (const auto& r : shipped.Roads(year2)) {
    for (const auto& end : r.ends) {
      if (end.empty()) continue;
      ++ends;
      EXPECT_EQ(ids.count(end.stored_id), 1u) << "road " << r.id;
    }
  }
  EXPECT_EQ(ends, manifest.road_ends);
  EXPECT_TRUE(shipped.CheckIntegrity().empty());
  // The aircraft path is read-only.
  EXPECT_THROW(shipped.CreateSurvey(full.Surveys()[0]), OutputError);
  EXPECT_THROW(shipped.UpdateIntersectionLineages({{*ids.begin(), *ids.begin(), 3}}), OutputError);
  EXPECT_EQ(shipped.Intersections(year2).front().persistence,
            full.IntersectionsById({*ids.begin()}).front().persistence);

  // GDAL reads it as a GeoPackage with both layers.
  const std::string cmd =
      "ogrinfo -ro -so -al " + ship + " > " + tmp_.Path("ogrinfo.txt") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << Slurp(tmp_.Path("ogrinfo.txt"));
  const std::string info = Slurp(tmp_.Path("ogrinfo.txt"));
  EXPECT_NE(info.find("Layer name: intersections"), std::string::npos) << info;
  EXPECT_NE(info.find("Feature Count: " + std::to_string(manifest.intersections)),
            std::string::npos)
      << info;
  EXPECT_NE(info.find("Layer name: roads"), std::string::npos) << info;
}

void CopyShip(const std::string& from, const std::string& to) {
  std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing);
  // The manifest names its file: a copy needs its own.
  store::ShipManifest m = store::ReadShipManifest(store::ShipManifestPath(from));
  m.file_name = std::filesystem::path(to).filename().string();
  std::ofstream(store::ShipManifestPath(to)) << store::ShipManifestJson(m);
}

std::string OpenError(const std::string& path) {
  try {
    store::OpenShipFile(path);
  } catch (const InputError& e) {
    return e.what();
  } catch (const Error& e) {
    return std::string("wrong kind: ") + e.what();
  }
  return "opened";
}

// The immutable mode (trusted_schema off, cell_size_check on) reads a full
// store as the read-only one does, and refuses writes.
TEST_F(ShipTest, ImmutableStoreOpenReadsAndRefusesWrites) {
  const store::Store read_only(store_, store::OpenMode::kReadOnly);
  store::Store immutable(store_, store::OpenMode::kImmutable);
  EXPECT_FALSE(immutable.is_ship_file());
  const LonLat a = GridPoint(2, 2), b = GridPoint(5, 5);
  const store::LonLatBox box{a.lon_deg, a.lat_deg, b.lon_deg, b.lat_deg};
  const auto expected = read_only.QueryBox(box);
  ASSERT_EQ(expected.size(), 16u + 9u);  // year2 is 0.4 m north-east
  ExpectSameIntersections(immutable.QueryBox(box), expected);
  EXPECT_EQ(immutable.QueryRoadsBox(box).size(), read_only.QueryRoadsBox(box).size());
  EXPECT_THROW(immutable.CreateSurvey(read_only.Surveys()[0]), Error);
  EXPECT_THROW(immutable.UpdateIntersectionLineages({{expected[0].id, expected[0].id, 3}}),
               OutputError);
  EXPECT_EQ(read_only.IntersectionsById({expected[0].id})[0].persistence, expected[0].persistence);
}

TEST_F(ShipTest, EveryCorruptionIsRefusedWithOneClearLine) {
  const std::string ship = tmp_.Path("ship.gpkg");
  exports::Ship(Corridor(ship));
  const auto size = static_cast<int64_t>(std::filesystem::file_size(ship));
  const int64_t page = 1024;
  ASSERT_GT(size, 8 * page);
  // One flipped byte: the header, a data page, the last page, the last byte.
  for (const int64_t at : {int64_t{18}, 3 * page + 100, size / 2, size - page + 7, size - 1}) {
    const std::string copy = tmp_.Path("flip.gpkg");
    CopyShip(ship, copy);
    {
      std::fstream f(copy, std::ios::in | std::ios::out | std::ios::binary);
      f.seekg(at);
      char c = 0;
      f.read(&c, 1);
      c = static_cast<char>(c ^ 0x10);
      f.seekp(at);
      f.write(&c, 1);
    }
    const std::string error = OpenError(copy);
    EXPECT_NE(error.find("differs from the manifest's"), std::string::npos) << at << ": " << error;
    EXPECT_NE(error.find("(modified): refused"), std::string::npos) << error;
    EXPECT_EQ(error.find('\n'), std::string::npos);
  }
  // Truncated, by a page and by one byte.
  for (const int64_t cut : {page, int64_t{1}}) {
    const std::string copy = tmp_.Path("short.gpkg");
    CopyShip(ship, copy);
    std::filesystem::resize_file(copy, static_cast<uintmax_t>(size - cut));
    const std::string error = OpenError(copy);
    EXPECT_NE(error.find("truncated or extended"), std::string::npos) << error;
  }
  // A row edited through sqlite3.
  {
    const std::string copy = tmp_.Path("edited.gpkg");
    CopyShip(ship, copy);
    Sql(copy,
        "UPDATE intersections SET height_mm = height_mm + 1000 WHERE fid = "
        "(SELECT MIN(fid) FROM intersections)");
    EXPECT_NE(OpenError(copy).find("(modified): refused"), std::string::npos) << OpenError(copy);
  }
  // Edited and the manifest rehashed to match: the counts still give it away.
  {
    const std::string copy = tmp_.Path("rehashed.gpkg");
    CopyShip(ship, copy);
    Sql(copy, "DELETE FROM roads WHERE fid = (SELECT MIN(fid) FROM roads)");
    store::ShipManifest m = store::ReadShipManifest(store::ShipManifestPath(copy));
    m.sha256 = Sha256OfFile(copy, &m.size_bytes);
    std::ofstream(store::ShipManifestPath(copy)) << store::ShipManifestJson(m);
    EXPECT_NE(OpenError(copy).find("roads but the manifest says"), std::string::npos)
        << OpenError(copy);
  }
  // Mismatched: another file's manifest, no manifest, a manifest naming
  // another file, a newer ship format.
  {
    const std::string other = tmp_.Path("other.gpkg");
    exports::Ship(Box(other, 0, 0, 3, 3));
    const std::string copy = tmp_.Path("mixed.gpkg");
    CopyShip(ship, copy);
    store::ShipManifest m = store::ReadShipManifest(store::ShipManifestPath(other));
    m.file_name = "mixed.gpkg";
    std::ofstream(store::ShipManifestPath(copy)) << store::ShipManifestJson(m);
    EXPECT_NE(OpenError(copy).find("refused"), std::string::npos) << OpenError(copy);

    std::filesystem::remove(store::ShipManifestPath(copy));
    EXPECT_NE(OpenError(copy).find("no manifest"), std::string::npos) << OpenError(copy);

    std::filesystem::copy_file(store::ShipManifestPath(ship), store::ShipManifestPath(copy));
    EXPECT_NE(OpenError(copy).find("the manifest describes 'ship.gpkg'"), std::string::npos)
        << OpenError(copy);
  }
  {
    const std::string copy = tmp_.Path("newer.gpkg");
    CopyShip(ship, copy);
    Sql(copy, "UPDATE ship_schema SET version = 99");
    store::ShipManifest m = store::ReadShipManifest(store::ShipManifestPath(copy));
    m.sha256 = Sha256OfFile(copy, &m.size_bytes);
    m.ship_format_version = 99;
    std::ofstream(store::ShipManifestPath(copy)) << store::ShipManifestJson(m);
    EXPECT_THROW(store::OpenShipFile(copy), IncompatibleError);
  }
  // The original still opens.
  EXPECT_EQ(OpenError(ship), "opened");
}

// Found by tests/fuzz/ship_manifest: an empty or non-JSON manifest stopped
// on an internal check (SQLite's json_type() raising "malformed JSON"), and
// an integer beyond int64 read as its first digit. Both are InputErrors
// naming the manifest.
TEST(ShipManifest, NotJsonOrIntegersOutOfRangeAreInputErrors) {
  TempDir tmp;
  const std::string path = tmp.Path("town.gpkg.manifest.json");
  const auto manifest = [](const std::string& size_bytes) {
    return R"({"format": "survey-ship-manifest", "format_version": 1, "file": "town.gpkg",)"
           R"( "size_bytes": )" +
           size_bytes + R"(, "sha256": ")" + std::string(64, '0') +
           R"(", "ship_format_version": 1, "store_schema_version": 5,)"
           R"( "software_version": "0.1.0", "created_utc": "2026-01-01T00:00:00Z",)"
           R"( "source_store": "s.gpkg", "counts": {"intersections": 3, "roads": 2,)"
           R"( "road_ends": 4}, "surveys": []})";
  };
  std::ofstream(path) << manifest("65536");
  EXPECT_EQ(store::ReadShipManifest(path).size_bytes, 65536);
  for (const std::string& text : {std::string(),
                                  std::string("not json"),
                                  std::string("[1]"),
                                  manifest("123456789012345678901234"),
                                  manifest("1e3")}) {
    SCOPED_TRACE(text);
    std::ofstream(path, std::ios::trunc) << text;
    try {
      store::ReadShipManifest(path);
      ADD_FAILURE() << "read";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
    }
  }
}

TEST_F(ShipTest, StableKeepsTheFeaturesSeenInAtLeastKSurveys) {
  const std::string all = tmp_.Path("all.gpkg"), stable = tmp_.Path("stable.gpkg");
  ShipOptions o = Box(all, -1, -1, kGrid, kGrid);
  exports::Ship(o);
  o.output = stable;
  o.min_surveys = 2;
  const exports::ShipSummary s = exports::Ship(o);
  const store::Store full(store_, store::OpenMode::kReadOnly);
  const store::SurveyId year2 = full.FindSurvey("year2")->id;
  std::set<store::IntersectionId> persistent;
  for (const auto& x : full.Intersections(year2)) {
    if (x.persistence >= 2) persistent.insert(x.id);
  }
  const store::Store shipped = store::OpenShipFile(stable);
  std::set<store::IntersectionId> got;
  for (const auto& x : shipped.Intersections(year2)) {
    EXPECT_GE(x.persistence, 2);
    got.insert(x.id);
  }
  EXPECT_EQ(got, persistent);
  EXPECT_EQ(static_cast<int64_t>(got.size()), s.manifest.intersections);
  // Roads: at least one intersection end, all of them stable.
  int64_t expected_roads = 0;
  for (const auto& r : full.Roads(year2)) {
    bool any = false, all_stable = true;
    for (const auto& end : r.ends) {
      if (end.empty()) continue;
      any = true;
      all_stable = all_stable && persistent.count(end.stored_id) == 1;
    }
    expected_roads += any && all_stable;
  }
  EXPECT_EQ(s.manifest.roads, expected_roads);
  EXPECT_LT(s.manifest.roads, store::OpenShipFile(all).Info().roads);
  EXPECT_NE(s.manifest.selection_json.find("\"min_surveys\":2"), std::string::npos);

  // K = 1 is every feature; K = 3 is more surveys than the store holds.
  o.output = tmp_.Path("k3.gpkg");
  o.min_surveys = 3;
  try {
    exports::Ship(o);
    ADD_FAILURE() << "--stable 3 accepted";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("K must be in [1, 2]"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(o.output));
  // Based on year1, K = 2 exceeds the surveys up to it.
  o.survey = "year1";
  o.latest = false;
  o.min_surveys = 2;
  EXPECT_THROW(exports::Ship(o), OptionError);
}

TEST_F(ShipTest, BoxAndPolygonRegionsGiveTheStoresFeatures) {
  const std::string box_ship = tmp_.Path("box.gpkg");
  ShipOptions o = Box(box_ship, 2.5, 2.5, 6.5, 5.5);
  o.survey = "year1";
  o.latest = false;
  const exports::ShipSummary s = exports::Ship(o);
  const store::Store full(store_, store::OpenMode::kReadOnly);
  const auto in_box = full.QueryBox(o.region.box, 1);
  EXPECT_EQ(s.region_intersections, static_cast<int64_t>(in_box.size()));
  EXPECT_EQ(in_box.size(), 4u * 3u);
  const store::Store shipped = store::OpenShipFile(box_ship);
  ExpectSameIntersections(shipped.QueryBox(o.region.box), in_box);
  const auto roads = full.QueryRoadsBox(o.region.box, 1);
  EXPECT_EQ(s.manifest.roads, static_cast<int64_t>(roads.size()));
  // The roads' far ends come along.
  EXPECT_GT(s.end_intersections, 0);
  EXPECT_EQ(s.manifest.intersections, s.region_intersections + s.end_intersections);

  // The same box as a polygon (with a hole around one intersection).
  const LonLat a = GridPoint(2.5, 2.5), b = GridPoint(6.5, 5.5);
  const LonLat h0 = GridPoint(3.8, 3.8), h1 = GridPoint(4.2, 4.2);
  o.output = tmp_.Path("polygon.gpkg");
  o.region = ShipRegion();
  o.region.kind = ShipRegion::Kind::kPolygon;
  o.region.polygons = {{{{a.lon_deg, a.lat_deg},
                         {b.lon_deg, a.lat_deg},
                         {b.lon_deg, b.lat_deg},
                         {a.lon_deg, b.lat_deg}},
                        {{h0.lon_deg, h0.lat_deg},
                         {h1.lon_deg, h0.lat_deg},
                         {h1.lon_deg, h1.lat_deg},
                         {h0.lon_deg, h1.lat_deg}}}};
  const exports::ShipSummary p = exports::Ship(o);
  EXPECT_EQ(p.region_intersections, s.region_intersections - 1);
  EXPECT_NEAR(p.manifest.region_area_km2, 0.4 * 0.3 - 0.04 * 0.04, 0.002);
}

TEST_F(ShipTest, BadInputsLeaveNothingBehind) {
  auto expect_nothing = [&](const std::string& output) {
    EXPECT_FALSE(std::filesystem::exists(output));
    EXPECT_EQ(testing::TemporariesOf(output), 0);
    EXPECT_FALSE(std::filesystem::exists(store::ShipManifestPath(output)));
  };
  // An empty region (between the streets, off the grid).
  const std::string empty = tmp_.Path("empty.gpkg");
  ShipOptions o = Box(empty, 20, 20, 21, 21);
  try {
    exports::Ship(o);
    ADD_FAILURE() << "empty selection accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing to ship"), std::string::npos) << e.what();
  }
  expect_nothing(empty);
  // Unknown survey.
  o = Box(tmp_.Path("unknown.gpkg"), 0, 0, 3, 3);
  o.latest = false;
  o.survey = "year9";
  try {
    exports::Ship(o);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no survey named 'year9' (surveys: year1, year2)"),
              std::string::npos)
        << e.what();
  }
  expect_nothing(o.output);
  // An existing target without overwrite is left as it is.
  const std::string existing = tmp_.Path("existing.gpkg");
  { std::ofstream(existing) << "keep me"; }
  o = Box(existing, 0, 0, 3, 3);
  EXPECT_THROW(exports::Ship(o), OutputError);
  EXPECT_EQ(Slurp(existing), "keep me");
  o.overwrite = true;
  exports::Ship(o);
  EXPECT_NO_THROW(store::OpenShipFile(existing));
  // A folder that does not exist, one nobody can write (/proc).
  for (const std::string& output :
       {tmp_.Path("no/such/dir/ship.gpkg"), std::string("/proc/ship.gpkg")}) {
    o = Box(output, 0, 0, 3, 3);
    EXPECT_THROW(exports::Ship(o), OutputError) << output;
    expect_nothing(output);
  }
  // Not a store.
  o = Box(tmp_.Path("x.gpkg"), 0, 0, 3, 3);
  o.store_path = existing;  // a ship file
  EXPECT_THROW(exports::Ship(o), InputError);
  o.store_path = tmp_.Path("missing.gpkg");
  EXPECT_THROW(exports::Ship(o), InputError);
  expect_nothing(o.output);
}

// Seeded kill trials (issue 15): a child ships and is killed with SIGKILL
// after a pseudo-random delay; afterwards there is no target file, or one
// that verifies, and never a file under the target name that does not.
TEST_F(ShipTest, KilledMidShipLeavesNoTargetOrAVerifiedOne) {
  const std::string output = tmp_.Path("killed.gpkg");
  // Delays spread over 1.6 times an uninterrupted run, so some kills land
  // after the renames.
  const auto start = std::chrono::steady_clock::now();
  exports::Ship(Corridor(tmp_.Path("timed.gpkg")));
  const auto run_us = std::chrono::duration_cast<std::chrono::microseconds>(
                          std::chrono::steady_clock::now() - start)
                          .count();
  const unsigned range_us = static_cast<unsigned>(1.6 * static_cast<double>(run_us)) + 1;
  unsigned seed = 15;
  int complete = 0, absent = 0;
  for (int trial = 0; trial < 16; ++trial) {
    std::filesystem::remove(output);
    std::filesystem::remove(store::ShipManifestPath(output));
    seed = seed * 1103515245u + 12345u;
    const int delay_us = static_cast<int>((seed >> 8) % range_us);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      try {
        ShipOptions o = Corridor(output);
        exports::Ship(o);
      } catch (...) {
        _exit(1);
      }
      _exit(0);
    }
    usleep(static_cast<useconds_t>(delay_us));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    if (std::filesystem::exists(output)) {
      EXPECT_EQ(OpenError(output), "opened") << "trial " << trial << ", " << delay_us << " us";
      ++complete;
    } else {
      ++absent;
    }
  }
  std::printf("kill trials (run %lld us): %d complete, %d without a target\n",
              static_cast<long long>(run_us),
              complete,
              absent);
}

}  // namespace
}  // namespace survey::testing

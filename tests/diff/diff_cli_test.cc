// survey diff through the binary: a survey diffed with itself, bad input
// (unknown and ambiguous survey names, surveys that do not overlap, an
// existing output), the outputs, and the source store left unchanged unless
// --write-layer is given.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "survey/classify/training.h"
#include "survey/ingest/ingest.h"
#include "survey/ingest/sha256.h"
#include "survey/sim/scene.h"
#include "survey/store/store.h"

#include "cli_support.h"
#include "sim_support.h"
#include "store/store_support.h"
#include "test_support.h"

namespace survey {
namespace {

using testing::RunSurvey;

// A small two-year scene ingested into `db`; origin_easting_m moves it.
void BuildStore(const testing::TempDir& tmp,
                const std::string& name,
                double origin_easting_m,
                int years,
                const std::string& db) {
  sim::SceneOptions o;
  o.seed = 5;
  o.years = years;
  o.width_m = 300;
  o.height_m = 300;
  o.origin_easting_m = origin_easting_m;
  const sim::Scene scene = sim::GenerateScene(o);
  const std::string dir = tmp.Path(name);
  sim::WriteScene(scene, dir);
  const std::string model = dir + "/model.yml";
  classify::Train({testing::TrainingImageFromEpoch(scene.epochs[0], o.gsd_m)}, {}).Save(model);
  for (const sim::Epoch& e : scene.epochs) {
    ingest::IngestOptions io;
    io.db_path = db;
    io.survey_name = name + "-" + e.name;
    io.acquisition_date = e.date;
    io.inputs = {dir + "/" + e.name + ".tif"};
    io.model_path = model;
    io.threads = 2;
    ingest::Ingest(io);
  }
}

std::string Hash(const std::string& path) { return ingest::Sha256OfFile(path); }

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(DiffCli, SelfDiffBadInputAndOutputs) {
  testing::TempDir tmp;
  const std::string db = tmp.Path("a.gpkg"), far = tmp.Path("far.gpkg");
  BuildStore(tmp, "a", 362000.0, 2, db);
  BuildStore(tmp, "far", 372000.0, 1, far);  // 10 km east
  const std::string hash = Hash(db);

  // A survey diffed with itself: everything unchanged.
  const std::string out = tmp.Path("self.geojson");
  testing::CliResult r =
      RunSurvey("diff --quiet --db " + db + " --from a-year1 --to a-year1 --json -o " + out, tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("\"added\": 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"removed\": 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"changed\": 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"not_observed\": 0"), std::string::npos) << r.out;
  EXPECT_EQ(Count(r.out, "\"added\": 0"), 3) << r.out;  // intersections, roads, road length
  const std::string geojson = testing::Slurp(out);
  EXPECT_GT(Count(geojson, "\"kind\": \"unchanged\""), 10);
  EXPECT_EQ(Count(geojson, "\"kind\": \"removed\""), 0);
  EXPECT_EQ(Hash(db), hash) << "a diff without --write-layer must not touch the store";

  // The two years: outputs, and the store unchanged.
  const std::string changes = tmp.Path("changes.geojson"), summary = tmp.Path("summary.json"),
                    map = tmp.Path("change.png");
  r = RunSurvey("diff --db " + db + " --from a-year1 --to a-year2 -o " + changes + " --summary " +
                    summary + " --map " + map,
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("misregistration"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(changes));
  EXPECT_TRUE(std::filesystem::exists(map));
  EXPECT_NE(testing::Slurp(summary).find("\"offset_sigma_m\""), std::string::npos);
  EXPECT_EQ(Hash(db), hash);

  // An existing output without --overwrite: exit 5, the file kept.
  const std::string before = testing::Slurp(changes);
  r = RunSurvey("diff --db " + db + " --from a-year1 --to a-year2 -o " + changes, tmp);
  EXPECT_EQ(r.exit_code, 5);
  testing::ExpectOneErrorLine(r, "--overwrite");
  EXPECT_EQ(testing::Slurp(changes), before);
  r = RunSurvey(
      "diff --quiet --overwrite --db " + db + " --from a-year1 --to a-year2 -o " + changes, tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;

  // Unknown survey: exit 3, nothing written.
  const std::string none = tmp.Path("none.geojson");
  r = RunSurvey("diff --db " + db + " --from a-year1 --to nope -o " + none, tmp);
  EXPECT_EQ(r.exit_code, 3);
  testing::ExpectOneErrorLine(r, "no survey named 'nope'");
  EXPECT_FALSE(std::filesystem::exists(none));
  EXPECT_EQ(testing::TemporariesOf(none), 0);

  // Ambiguous: a store of two surveys without a name: exit 2.
  r = RunSurvey("diff --from-db " + db + " --to-db " + far + " -o " + none, tmp);
  EXPECT_EQ(r.exit_code, 2);
  testing::ExpectOneErrorLine(r, "name one with --from/--to");

  // Surveys that do not overlap: exit 3.
  r = RunSurvey("diff --quiet --from-db " + db + " --from a-year1 --to-db " + far + " -o " + none,
                tmp);
  EXPECT_EQ(r.exit_code, 3);
  testing::ExpectOneErrorLine(r, "do not overlap");
  EXPECT_FALSE(std::filesystem::exists(none));

  // Missing options: exit 2.
  r = RunSurvey("diff --db " + db + " --from a-year1 -o " + none, tmp);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(Hash(db), hash);

  // --write-layer: the changes as layers of the store.
  r = RunSurvey("diff --quiet --write-layer --db " + db + " --from a-year1 --to a-year2", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  {
    store::Store st(db, store::OpenMode::kReadOnly);
    EXPECT_TRUE(st.CheckIntegrity().empty());
  }
  // Twice: the rows are replaced, not doubled.
  const std::string once = testing::QuerySql(db, "SELECT COUNT(*) FROM change_roads");
  r = RunSurvey("diff --quiet --write-layer --db " + db + " --from a-year1 --to a-year2", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(testing::QuerySql(db, "SELECT COUNT(*) FROM change_roads"), once);
  EXPECT_NE(once, "0");
  EXPECT_EQ(
      testing::QuerySql(db, "SELECT COUNT(*) FROM layer_styles WHERE f_table_name LIKE 'change_%'"),
      "2");

  // A store without tile coverage (surveys ingested before schema version
  // 5): unknown, so nothing removed or added, and the summary says so.
  const std::string old_store = tmp.Path("old.gpkg");
  std::filesystem::copy_file(db, old_store);
  testing::ExecSql(old_store, "DELETE FROM tile_coverage");
  r = RunSurvey("diff --quiet --db " + old_store + " --from a-year1 --to a-year2 --json", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"coverage_source\": \"unknown:"), std::string::npos) << r.out;
  EXPECT_EQ(Count(r.out, "\"removed\": 0"), 3) << r.out;  // intersections, roads, lengths
  EXPECT_EQ(Count(r.out, "\"added\": 0"), 3) << r.out;

  // A version-4 store (no tile_coverage, no change layers) diffs read-only,
  // without a migration: the file is unchanged.
  const std::string v4 = tmp.Path("v4.gpkg");
  std::filesystem::copy_file(db, v4);
  testing::ExecSql(v4,
                   "DROP TABLE tile_coverage; DROP TABLE change_intersections; "
                   "DROP TABLE change_roads; DROP TABLE rtree_change_intersections_geom; "
                   "DROP TABLE rtree_change_roads_geom; "
                   "DELETE FROM gpkg_contents WHERE table_name LIKE 'change_%'; "
                   "DELETE FROM gpkg_geometry_columns WHERE table_name LIKE 'change_%'; "
                   "DELETE FROM gpkg_extensions WHERE table_name LIKE 'change_%'; "
                   "DELETE FROM layer_styles WHERE f_table_name LIKE 'change_%'; "
                   "UPDATE survey_schema SET version = 4; PRAGMA wal_checkpoint(TRUNCATE);");
  const std::string v4_hash = Hash(v4);
  const std::string v4_changes = tmp.Path("v4.geojson");
  r = RunSurvey("diff --db " + v4 + " --from a-year1 --to a-year2 --json -o " + v4_changes, tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"coverage_source\": \"unknown:"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("unknown:"), std::string::npos) << r.err;  // said on stderr too
  EXPECT_EQ(Count(r.out, "\"removed\": 0"), 3) << r.out;
  EXPECT_TRUE(std::filesystem::exists(v4_changes));
  EXPECT_EQ(Hash(v4), v4_hash);
  EXPECT_EQ(testing::QuerySql(v4, "SELECT version FROM survey_schema"), "4");
}

}  // namespace
}  // namespace survey

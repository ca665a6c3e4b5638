// Real data: Joplin 2009 vs 2011 (roads unchanged, houses destroyed by the
// 2011 tornado). Both years are ingested through the CLI, diffed with the
// change map over the imagery and the change layers written; the verdicts
// are scored against the hand-drawn streets of tests/data (27 intersections,
// the same in both years): most must come out unchanged or not observed,
// not removed. Skips with a message without ../shared/data.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>

#include "survey/diff/diff.h"
#include "survey/eval/geometry.h"
#include "survey/eval/road_graph.h"
#include "survey/eval/vector_io.h"
#include "survey/store/store.h"

#include "cli_support.h"
#include "test_support.h"

namespace survey {
namespace {

using eval::Vec2;

TEST(DiffJoplin, StreetsOfTheDebrisFieldAreNotRemoved) {
  SURVEY_REQUIRE_DATA(y2009, "joplin/joplin_2009_utm15n.tif");
  SURVEY_REQUIRE_DATA(y2011, "joplin/joplin_2011_utm15n.tif");
  testing::TempDir tmp;
  const std::string db = tmp.Path("joplin.gpkg");
  testing::CliResult r = testing::RunSurvey(
      "ingest --quiet --db " + db + " --survey joplin-2009 --date 2009-06-01 " + y2009, tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = testing::RunSurvey(
      "ingest --quiet --db " + db + " --survey joplin-2011 --date 2011-06-01 " + y2011, tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string map = tmp.Path("change.png");
  r = testing::RunSurvey("diff --db " + db + " --from joplin-2009 --to joplin-2011 -o " +
                             tmp.Path("changes.geojson") + " --summary " + tmp.Path("s.json") +
                             " --map " + map + " --from-image " + y2009 + " --to-image " + y2011 +
                             " --write-layer",
                         tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::printf("%s", r.err.c_str());
  EXPECT_TRUE(std::filesystem::exists(map));

  store::Store st(db, store::OpenMode::kReadOnly);
  const diff::SurveyData from = diff::LoadSurvey(st, "joplin-2009");
  const diff::SurveyData to = diff::LoadSurvey(st, "joplin-2011");
  const diff::DiffResult result = diff::Diff(from, to, diff::DiffOptions{});
  EXPECT_EQ(result.coverage_source, "tile_coverage");

  // The hand-drawn streets and their intersections, in the diff's frame.
  const eval::LocalFrame frame(result.frame_origin.lon_deg, result.frame_origin.lat_deg);
  const eval::VectorFeatures truth =
      eval::ReadVectorFeatures(std::string(SURVEY_SOURCE_DIR) + "/tests/data/joplin_roads.geojson");
  std::vector<eval::Polyline> streets;
  for (const auto& line : truth.lines) {
    eval::Polyline l;
    for (const auto& p : line) l.push_back(frame.EnuFromLonLat(p.x(), p.y()));
    streets.push_back(std::move(l));
  }
  const std::vector<eval::Junction> junctions =
      eval::DeriveJunctions(eval::BuildRoadGraph(streets, 1.0), 20.0);
  ASSERT_EQ(junctions.size(), 27u);

  // Each drawn intersection: the verdict on the nearest 2009 intersection
  // within 8 m, or "not extracted in 2009".
  std::map<std::string, int> verdicts;
  for (const eval::Junction& j : junctions) {
    const diff::Change* best = nullptr;
    double best_d = 8.0;
    for (const diff::Change& c : result.changes) {
      if (c.road || !c.from_id) continue;
      const double d =
          (frame.EnuFromLonLat(c.geometry[0].lon_deg, c.geometry[0].lat_deg) - j.position_m).norm();
      if (d <= best_d) best = &c, best_d = d;
    }
    ++verdicts[best ? diff::KindName(best->kind) : "not extracted in 2009"];
  }
  // Road length called removed that lies on a drawn street (within 6 m).
  const eval::SegmentIndex index(streets, 20.0);
  double removed_m = 0.0, removed_on_streets_m = 0.0;
  for (const diff::Change& c : result.changes) {
    if (!c.road || c.kind != diff::Kind::kRemoved) continue;
    for (size_t k = 0; k + 1 < c.geometry.size(); ++k) {
      const Vec2 a = frame.EnuFromLonLat(c.geometry[k].lon_deg, c.geometry[k].lat_deg);
      const Vec2 b = frame.EnuFromLonLat(c.geometry[k + 1].lon_deg, c.geometry[k + 1].lat_deg);
      removed_m += (b - a).norm();
      if (index.Nearest(0.5 * (a + b), 6.0).found) removed_on_streets_m += (b - a).norm();
    }
  }
  const ingest::Misregistration& m = result.misregistration;
  std::printf("Joplin diff: misregistration %s\n", m.Summary().c_str());
  std::printf(
      "intersections (unchanged/added/removed/changed/not observed): %d %d %d %d %d; "
      "roads: %d %d %d %d %d\n",
      result.intersections_by_kind[0],
      result.intersections_by_kind[1],
      result.intersections_by_kind[2],
      result.intersections_by_kind[3],
      result.intersections_by_kind[4],
      result.roads_by_kind[0],
      result.roads_by_kind[1],
      result.roads_by_kind[2],
      result.roads_by_kind[3],
      result.roads_by_kind[4]);
  std::printf("the 27 drawn intersections:");
  for (const auto& [k, n] : verdicts) std::printf(" %s %d,", k.c_str(), n);
  std::printf("\nroad called removed: %.0f m, %.0f m of it on drawn streets; covered %.3f km2\n",
              removed_m,
              removed_on_streets_m,
              result.covered_km2);

  // The misregistration agrees with the lineage estimate (-0.49, -2.23) m.
  EXPECT_NEAR(m.offset_m.x, -0.49, 1.0);
  EXPECT_NEAR(m.offset_m.y, -2.23, 1.0);
  EXPECT_LT(std::abs(m.rotation_deg()), 0.5);
  // Floors under the figures measured (README): of the 27 drawn (physically
  // unchanged) intersections at most 1 removed (measured 0; 14 unchanged, 3 changed, 10 not
  // extracted in 2009), and among those extracted in 2009 most are unchanged, changed in their
  // extracted branches or not observed.
  EXPECT_LE(verdicts["removed"], 1);
  EXPECT_GE(verdicts["unchanged"] + verdicts["not_observed"], 12);
  EXPECT_LE(removed_on_streets_m, 300.0);
}

}  // namespace
}  // namespace survey

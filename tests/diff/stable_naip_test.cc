// Real data: the four NAIP North Dakota years (5 m, R G B NIR) in one store.
// No intersection repeats there, so lineage finds nothing stable; the road
// consensus (diff/stable.h) gives `survey ship --stable 2` a file, scored
// against the hand-drawn section-line road of tests/data. Skips without
// ../shared/data.
#include <gtest/gtest.h>

#include <cstdio>

#include "survey/eval/geometry.h"
#include "survey/eval/vector_io.h"
#include "survey/store/ship_file.h"

#include "cli_support.h"
#include "test_support.h"

namespace survey {
namespace {

using eval::Vec2;

TEST(StableNaip, FourSurveysGiveAStableShipFileOnTheSectionLineRoad) {
  SURVEY_REQUIRE_DATA(y2009, "naip_nd/naip_nd_20090818.tif");
  SURVEY_REQUIRE_DATA(y2012, "naip_nd/naip_nd_20120731.tif");
  SURVEY_REQUIRE_DATA(y2016, "naip_nd/naip_nd_20160816.tif");
  SURVEY_REQUIRE_DATA(y2020, "naip_nd/naip_nd_20200831.tif");
  testing::TempDir tmp;
  const std::string db = tmp.Path("naip.gpkg");
  for (const auto& [name, date, path] :
       {std::tuple<std::string, std::string, std::string>{"naip-2009", "2009-08-18", y2009},
        {"naip-2012", "2012-07-31", y2012},
        {"naip-2016", "2016-08-16", y2016},
        {"naip-2020", "2020-08-31", y2020}}) {
    const testing::CliResult r = testing::RunSurvey(
        "ingest --quiet --db " + db + " --survey " + name + " --date " + date + " " + path, tmp);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const std::string out = tmp.Path("stable.gpkg");
  testing::CliResult r = testing::RunSurvey(
      "ship --db " + db + " -o " + out + " --stable 2 --no-road-consensus --bbox -180 -90 180 90",
      tmp);
  EXPECT_EQ(r.exit_code, 3) << r.err;  // lineage alone: nothing to ship
  EXPECT_NE(r.err.find("nothing to ship"), std::string::npos) << r.err;
  r = testing::RunSurvey("ship --db " + db + " -o " + out + " --stable 2 --bbox -180 -90 180 90",
                         tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::printf("%s", r.err.c_str());
  r = testing::RunSurvey("verify --quiet " + out, tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;

  // The shipped roads' length within 15 m of the drawn section-line road.
  const store::Store shipped = store::OpenShipFile(out);
  const std::vector<store::RoadRecord> roads = shipped.Roads(shipped.Surveys().at(0).id);
  ASSERT_FALSE(roads.empty());
  const eval::LocalFrame frame(roads[0].polyline[0].lon_deg, roads[0].polyline[0].lat_deg);
  const eval::VectorFeatures truth = eval::ReadVectorFeatures(std::string(SURVEY_SOURCE_DIR) +
                                                              "/tests/data/naip_nd_roads.geojson");
  std::vector<eval::Polyline> lines;
  for (const auto& line : truth.lines) {
    eval::Polyline l;
    for (const auto& p : line) l.push_back(frame.EnuFromLonLat(p.x(), p.y()));
    lines.push_back(std::move(l));
  }
  const eval::SegmentIndex index(lines, 50.0);
  double total_m = 0.0, on_m = 0.0;
  for (const store::RoadRecord& road : roads) {
    for (size_t k = 0; k + 1 < road.polyline.size(); ++k) {
      const Vec2 a = frame.EnuFromLonLat(road.polyline[k].lon_deg, road.polyline[k].lat_deg);
      const Vec2 b =
          frame.EnuFromLonLat(road.polyline[k + 1].lon_deg, road.polyline[k + 1].lat_deg);
      total_m += (b - a).norm();
      if (index.Nearest(0.5 * (a + b), 15.0).found) on_m += (b - a).norm();
    }
  }
  std::printf(
      "stable 2: %zu roads, %.0f m, %.0f m on the drawn road\n", roads.size(), total_m, on_m);
  // Measured (2026-12-25): 13 roads, 1496 m, 85% on the drawn road (the
  // --latest file: 52%).
  EXPECT_GE(roads.size(), 5u);
  EXPECT_GE(on_m, 0.7 * total_m);
}

}  // namespace
}  // namespace survey

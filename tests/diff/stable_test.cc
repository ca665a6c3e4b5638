// Road consensus for stable ship files (diff/stable.h): roads without any
// intersection (section-line roads, as in NAIP) are stable when K surveys
// see them after alignment; the ship file of --stable K holds them, where
// lineage alone finds nothing to ship.
#include "survey/diff/stable.h"

#include <gtest/gtest.h>

#include "survey/export/ship.h"
#include "survey/store/ship_file.h"
#include "survey/util/error.h"

#include "../export/ship_support.h"
#include "test_support.h"

namespace survey {
namespace {

using testing::GridPoint;
using testing::GridRoad;

// One survey of roads only (no intersection), each road from grid point a
// to b (in 100 m units), shifted by shift_m east and north.
store::SurveyId WriteRoads(store::Store& store,
                           const std::string& name,
                           const std::string& date,
                           const std::vector<std::array<double, 4>>& roads,
                           double shift_m) {
  const store::SurveyId id = store.CreateSurvey(testing::SurveyOf(name, date, 5.0, "EPSG:32614"));
  std::vector<store::RoadRecord> records;
  for (const auto& r : roads)
    records.push_back(GridRoad(GridPoint(r[0], r[1], shift_m), GridPoint(r[2], r[3], shift_m)));
  store.WriteTile(id, "r0c0/1x1", {}, records);
  store.FinishSurvey(id);
  return id;
}

TEST(StableRoads, RoadsSeenInKSurveysShipWithoutIntersections) {
  testing::TempDir tmp;
  const std::string db = tmp.Path("roads.gpkg");
  // Two section lines in every year (one east-west, one north-south, not
  // joined), a road only 2009 saw, one 2012 and 2016 saw, one only 2016.
  const std::array<double, 4> ew = {0, 0, 4, 0}, ns = {6, -2, 6, 2}, a = {0, 3, 3, 3},
                              b = {0, -3, 3, -3}, c = {8, -2, 8, 2};
  {
    store::Store st(db, store::OpenMode::kCreate);
    WriteRoads(st, "y2009", "2009-08-18", {ew, ns, a}, 0.0);
    WriteRoads(st, "y2012", "2012-07-31", {ew, ns, b}, 2.0);
    WriteRoads(st, "y2016", "2016-08-16", {ew, ns, b, c}, -1.5);
  }
  const store::Store st(db, store::OpenMode::kReadOnly);
  const store::SurveyRecord base = *st.FindSurvey("y2016");
  const std::vector<store::RoadRecord> roads = st.Roads(base.id);
  ASSERT_EQ(roads.size(), 4u);
  auto ids = [&](std::vector<int> indices) {
    std::vector<store::RoadId> out;
    for (int k : indices) out.push_back(roads[k].id);
    return out;
  };
  const diff::StableRoadsOptions options;
  const diff::StableRoads two = diff::FindStableRoads(st, base, 2, options);
  EXPECT_EQ(two.road_ids, ids({0, 1, 2}));
  EXPECT_EQ(two.base_roads, 4);
  ASSERT_EQ(two.notes.size(), 2u);
  EXPECT_EQ(diff::FindStableRoads(st, base, 3, options).road_ids, ids({0, 1}));
  EXPECT_EQ(diff::FindStableRoads(st, base, 1, options).road_ids, ids({0, 1, 2, 3}));

  // The ship file: lineage alone has nothing stable here.
  exports::ShipOptions o;
  o.store_path = db;
  o.output = tmp.Path("stable.gpkg");
  o.region.box = {-180, -90, 180, 90};
  o.latest = true;
  o.min_surveys = 2;
  try {
    exports::Ship(o);
    ADD_FAILURE() << "lineage alone shipped roads without intersections";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing to ship"), std::string::npos) << e.what();
  }
  o.stable_roads = [&](const store::Store& st2, const store::SurveyRecord& base2, int k) {
    return diff::FindStableRoads(st2, base2, k, options).road_ids;
  };
  const exports::ShipSummary s = exports::Ship(o);
  EXPECT_EQ(s.manifest.roads, 3);
  EXPECT_EQ(s.manifest.intersections, 0);
  EXPECT_NE(s.manifest.selection_json.find("road consensus"), std::string::npos);
  const store::Store shipped = store::OpenShipFile(o.output);
  std::vector<store::RoadId> shipped_ids;
  for (const auto& r : shipped.Roads(shipped.Surveys().at(0).id)) shipped_ids.push_back(r.id);
  EXPECT_EQ(shipped_ids.size(), 3u);
}

TEST(StableRoads, BadOptions) {
  diff::StableRoadsOptions o;
  o.min_overlap = 0.0;
  EXPECT_THROW(o.Check(), OptionError);
  o.min_overlap = 1.5;
  EXPECT_THROW(o.Check(), OptionError);
}

}  // namespace
}  // namespace survey

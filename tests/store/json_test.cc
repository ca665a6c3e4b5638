// Store contents as JSON (store/json.h): the GeoJSON and JSON texts of
// records, exactly, and the store summary's figures.
#include "survey/store/json.h"

#include <gtest/gtest.h>

#include "store/store_support.h"
#include "test_support.h"

namespace survey::store {
namespace {

IntersectionRecord Sample() {
  IntersectionRecord x;
  x.id = 7;
  x.survey_id = 2;
  x.lineage_id = 5;
  x.persistence = 2;
  x.position = {-94.5, 37.25};
  x.height_m = 300.5;
  x.ecef_m = {1.5, -2.25, 3.0};
  x.branch_azimuths_deg = {0.0, 90.5, 180.0};
  x.angle_gaps_deg = {90.5, 89.5, 180.0};
  x.branch_widths_m = {6.0, 7.0, 8.0};
  return x;
}

RoadRecord SampleRoadRecord() {
  RoadRecord r;
  r.id = 3;
  r.survey_id = 9;  // not in the names: "survey" is ""
  r.lineage_id = 4;
  r.persistence = 1;
  r.polyline = {{-94.5, 37.25}, {-94.25, 37.5}};
  r.width_m = 7.5;
  r.length_m = 120.0;
  r.ends[0].stored_id = 7;
  return r;
}

TEST(StoreJson, FeaturesGeoJsonIntersectionsThenRoads) {
  const std::string text = FeaturesGeoJson({{2, "year2"}}, {Sample()}, {SampleRoadRecord()});
  EXPECT_EQ(text,
            "{\"type\":\"FeatureCollection\",\"features\":["
            "{\"type\":\"Feature\",\"id\":7,\"geometry\":{\"type\":\"Point\",\"coordinates\":"
            "[-94.5,37.25]},\"properties\":{\"id\":7,\"survey\":\"year2\",\"survey_id\":2,"
            "\"lineage_id\":5,\"persistence\":2,\"height_m\":300.5,\"ecef_m\":[1.5,-2.25,3],"
            "\"n_branches\":3,\"branch_azimuths_deg\":[0,90.5,180],\"angle_gaps_deg\":"
            "[90.5,89.5,180],\"branch_widths_m\":[6,7,8]}},"
            "{\"type\":\"Feature\",\"id\":3,\"geometry\":{\"type\":\"LineString\","
            "\"coordinates\":[[-94.5,37.25],[-94.25,37.5]]},\"properties\":{\"id\":3,"
            "\"survey\":\"\",\"survey_id\":9,\"lineage_id\":4,\"persistence\":1,\"width_m\":7.5,"
            "\"length_m\":120,\"intersection_ids\":[7,null]}}]}\n");
}

TEST(StoreJson, EmptyCollection) {
  EXPECT_EQ(FeaturesGeoJson({}, {}, {}), "{\"type\":\"FeatureCollection\",\"features\":[]}\n");
}

TEST(StoreJson, IntersectionsJsonCountsAndFields) {
  const std::string text = IntersectionsJson({Sample(), Sample()});
  EXPECT_EQ(text.rfind("{\n  \"count\": 2,\n  \"intersections\": [\n", 0), 0u) << text;
  EXPECT_NE(text.find("\"lon_deg\": -94.5"), std::string::npos) << text;
  EXPECT_NE(text.find("\"branch_widths_m\": [6,7,8]"), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(IntersectionsJson({}).find("\"count\": 0"), 4u);
}

TEST(StoreJson, InfoJsonOfAStore) {
  testing::TempDir tmp;
  const std::string path = tmp.Path("s.gpkg");
  {
    Store st(path, OpenMode::kCreate);
    const SurveyId s = st.CreateSurvey(testing::SampleSurvey("one"));
    st.WriteTile(s, "0_0", {testing::SampleIntersection(-94.5, 37.25)}, {});
    st.FinishSurvey(s);
  }
  const Store st(path, OpenMode::kReadOnly);
  const std::string text = InfoJson(st);
  EXPECT_EQ(text.rfind("{\n  \"path\": \"" + path + "\",\n", 0), 0u) << text;
  EXPECT_NE(text.find("\"intersections\": 1,"), std::string::npos) << text;
  EXPECT_NE(text.find("\"name\": \"one\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"status\": \"complete\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"extraction_parameters\": {\"knot_spacing_m\":12}"), std::string::npos)
      << text;
  EXPECT_NE(text.find("\"alignment\": null"), std::string::npos) << text;
  EXPECT_EQ(SurveyNames(st), (std::map<SurveyId, std::string>{{1, "one"}}));
}

}  // namespace
}  // namespace survey::store

// End-to-end evaluation from GeoJSON files, input parsing and errors, and
// the real-data check on the SpaceNet Vegas truth.
#include "survey/eval/evaluate.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "survey/eval/vector_io.h"
#include "survey/util/error.h"

#include "cli_support.h"
#include "test_support.h"

namespace survey::eval {
namespace {

// Features given in a local frame about (-94.55, 37.07) unless another
// origin is given, written as WGS84.
struct TestFeature {
  Polyline line;              // a LineString if non-empty, else
  Vec2 point = Vec2::Zero();  // a Point
  std::string properties = "{}";
};

void WriteGeoJson(const std::string& path,
                  const std::vector<TestFeature>& features,
                  double lon0_deg = -94.55,
                  double lat0_deg = 37.07) {
  const LocalFrame frame(lon0_deg, lat0_deg);
  auto coord = [&](const Vec2& p) {
    double lon = 0.0, lat = 0.0;
    frame.LonLatFromEnu(p, &lon, &lat);
    char buf[64];
    std::snprintf(buf, sizeof(buf), "[%.11f, %.11f]", lon, lat);
    return std::string(buf);
  };
  std::ofstream out(path);
  out << "{\"type\": \"FeatureCollection\", \"features\": [\n";
  for (size_t i = 0; i < features.size(); ++i) {
    const TestFeature& f = features[i];
    out << "{\"type\": \"Feature\", \"properties\": " << f.properties << ", \"geometry\": ";
    if (!f.line.empty()) {
      out << "{\"type\": \"LineString\", \"coordinates\": [";
      for (size_t k = 0; k < f.line.size(); ++k) out << (k ? ", " : "") << coord(f.line[k]);
      out << "]}";
    } else {
      out << "{\"type\": \"Point\", \"coordinates\": " << coord(f.point) << "}";
    }
    out << "}" << (i + 1 < features.size() ? "," : "") << "\n";
  }
  out << "]}\n";
}

// A + of two 200 m roads crossing at a shared vertex at the origin.
std::vector<TestFeature> Plus() {
  return {{{Vec2(-100, 0), Vec2(0, 0), Vec2(100, 0)}}, {{Vec2(0, -100), Vec2(0, 0), Vec2(0, 100)}}};
}

TEST(EvaluateFiles, PlusWithDerivedTruthJunction) {
  testing::TempDir tmp;
  WriteGeoJson(tmp.Path("truth.geojson"), Plus());
  // The same roads plus a junction 0.5 m off with azimuths given as a JSON
  // string (pred_a) or as an array (pred_b): errors 0.2, 0.1, 0.2, 0.3 deg
  // against the derived 0 / 90 / 180 / 270.
  for (const char* azimuths : {"\"[0.2, 90.1, 179.8, 270.3]\"", "[0.2, 90.1, 179.8, 270.3]"}) {
    std::vector<TestFeature> pred = Plus();
    TestFeature j;
    j.point = Vec2(0.5, 0.0);
    j.properties = std::string("{\"n_branches\": 4, \"branch_azimuths_deg\": ") + azimuths + "}";
    pred.push_back(j);
    WriteGeoJson(tmp.Path("pred.geojson"), pred);
    EvaluationFiles files;
    files.truth = tmp.Path("truth.geojson");
    files.pred = tmp.Path("pred.geojson");
    const EvaluationReport r = EvaluateFiles(files, {});
    EXPECT_EQ(r.truth_junction_source, "derived");
    EXPECT_EQ(r.junctions.truth_count, 1) << azimuths;
    EXPECT_EQ(r.junctions.matched, 1);
    EXPECT_NEAR(r.junctions.median_position_error_m, 0.5, 1e-4);
    EXPECT_DOUBLE_EQ(r.junctions.branch_count_agreement, 1.0);
    EXPECT_EQ(r.junctions.azimuth_branches, 4);
    EXPECT_NEAR(r.junctions.median_azimuth_error_deg, 0.2, 0.01);
    EXPECT_NEAR(r.junctions.mean_azimuth_error_deg, 0.2, 0.01);
    EXPECT_NEAR(r.centrelines.completeness, 1.0, 1e-12);
    EXPECT_NEAR(r.centrelines.truth_length_m, 400.0, 0.01);
    EXPECT_NEAR(r.apls.apls, 1.0, 1e-6);
    EXPECT_EQ(r.truth_lines, 2);
    EXPECT_EQ(r.pred_lines, 2);
    const std::string json = r.ToJson({});
    for (const char* key : {"\"junctions\"",
                            "\"centrelines\"",
                            "\"apls\"",
                            "\"parameters\"",
                            "\"gt_to_prop\"",
                            "\"control_points_gt\"",
                            "\"quality\""}) {
      EXPECT_NE(json.find(key), std::string::npos) << key;
    }
  }
}

TEST(EvaluateFiles, TruthJunctionFile) {
  testing::TempDir tmp;
  WriteGeoJson(tmp.Path("truth.geojson"), Plus());
  TestFeature tj;
  tj.properties = "{\"n_branches\": 3, \"branch_azimuths_deg\": [0, 90, 180]}";
  WriteGeoJson(tmp.Path("junctions.geojson"), {tj});
  TestFeature pj;
  pj.point = Vec2(3, 4);  // 5 m off
  pj.properties = "{\"n_branches\": 4}";
  WriteGeoJson(tmp.Path("pred.geojson"), {pj});
  EvaluationFiles files{
      tmp.Path("pred.geojson"), tmp.Path("truth.geojson"), tmp.Path("junctions.geojson")};
  const EvaluationReport r = EvaluateFiles(files, {});
  EXPECT_EQ(r.truth_junction_source, "file");
  EXPECT_EQ(r.junctions.matched, 1);
  EXPECT_NEAR(r.junctions.mean_position_error_m, 5.0, 1e-4);
  EXPECT_DOUBLE_EQ(r.junctions.branch_count_agreement, 0.0);
  EXPECT_EQ(r.junctions.azimuth_pairs, 0);
  // No predicted lines.
  EXPECT_DOUBLE_EQ(r.centrelines.completeness, 0.0);
  EXPECT_EQ(r.apls.apls, 0.0);
}

TEST(EvaluateFiles, ErrorsNameTheFile) {
  testing::TempDir tmp;
  WriteGeoJson(tmp.Path("truth.geojson"), Plus());
  EvaluationFiles files{tmp.Path("nope.geojson"), tmp.Path("truth.geojson"), ""};
  try {
    EvaluateFiles(files, {});
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.geojson: no such file"), std::string::npos)
        << e.what();
  }
  { std::ofstream(tmp.Path("notes.geojson")) << "not a vector file\n"; }
  files.pred = tmp.Path("notes.geojson");
  EXPECT_THROW(EvaluateFiles(files, {}), InputError);
  // Truth without lines.
  WriteGeoJson(tmp.Path("points.geojson"), {TestFeature{}});
  files = {tmp.Path("truth.geojson"), tmp.Path("points.geojson"), ""};
  try {
    EvaluateFiles(files, {});
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no line features"), std::string::npos) << e.what();
  }
  // An unparseable azimuth list.
  TestFeature bad;
  bad.properties = "{\"branch_azimuths_deg\": \"north-ish\"}";
  WriteGeoJson(tmp.Path("bad.geojson"), {bad});
  files = {tmp.Path("bad.geojson"), tmp.Path("truth.geojson"), ""};
  EXPECT_THROW(EvaluateFiles(files, {}), InputError);
  // Bad options come first.
  EvaluationOptions o;
  o.apls.snap_m = -1.0;
  EXPECT_THROW(EvaluateFiles(files, o), OptionError);
}

// The same + and prediction (moved 1.5 m east) near Joplin and astride the
// antimeridian (lon 180, Fiji's latitude) score the same; one stray line
// 1,000 km away is refused, naming its file and feature.
TEST(EvaluateFiles, AntimeridianAndFarAwayFeatures) {
  testing::TempDir tmp;
  // Arms of 104 m: no edge length near a multiple of the 50 m APLS spacing,
  // where the control point count jumps.
  const std::vector<TestFeature> truth = {{{Vec2(-104, 0), Vec2(0, 0), Vec2(104, 0)}},
                                          {{Vec2(0, -104), Vec2(0, 0), Vec2(0, 104)}}};
  std::vector<TestFeature> pred = truth;
  for (TestFeature& f : pred) {
    for (Vec2& p : f.line) p.x() += 1.5;
  }
  EvaluationFiles files{tmp.Path("pred.geojson"), tmp.Path("truth.geojson"), ""};
  EvaluationOptions o;
  o.pred_junctions_from_lines = true;
  WriteGeoJson(files.truth, truth);
  WriteGeoJson(files.pred, pred);
  const EvaluationReport joplin = EvaluateFiles(files, o);
  WriteGeoJson(files.truth, truth, 180.0, -16.5);
  WriteGeoJson(files.pred, pred, 180.0, -16.5);
  ASSERT_NE(testing::Slurp(files.truth).find("[-179.99"), std::string::npos);  // it does cross
  const EvaluationReport fiji = EvaluateFiles(files, o);
  EXPECT_NEAR(std::abs(fiji.frame_origin_lon_deg), 180.0, 1e-4);
  EXPECT_NEAR(fiji.frame_origin_lat_deg, -16.5, 1e-4);
  EXPECT_NEAR(fiji.centrelines.truth_length_m, 416.0, 0.01);
  EXPECT_NEAR(
      fiji.centrelines.matched_truth_length_m, joplin.centrelines.matched_truth_length_m, 0.01);
  EXPECT_NEAR(fiji.apls.apls, joplin.apls.apls, 1e-6);
  EXPECT_LT(fiji.apls.apls, 1.0);
  EXPECT_EQ(fiji.junctions.matched, 1);
  EXPECT_NEAR(fiji.junctions.median_position_error_m, 1.5, 1e-3);

  // A stray line 1,000 km north of the + (near Joplin) in the prediction.
  pred.push_back({{Vec2(0, 1e6), Vec2(100, 1e6)}});
  WriteGeoJson(files.truth, truth);
  WriteGeoJson(files.pred, pred);
  try {
    EvaluateFiles(files, o);
    ADD_FAILURE() << "a feature 1,000 km away was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(files.pred + ": feature 2 at ("), std::string::npos) << what;
    EXPECT_NE(what.find(" km from the median"), std::string::npos) << what;
  }
  // 90 km away is within the frame.
  pred.back() = {{Vec2(0, 9e4), Vec2(100, 9e4)}};
  WriteGeoJson(files.pred, pred);
  EXPECT_EQ(EvaluateFiles(files, o).pred_lines, 3);
}

TEST(Evaluate, EmptyTruthIsAnInputError) {
  EvaluationInputs in;
  in.pred_lines = {{Vec2(0, 0), Vec2(10, 0)}};
  EXPECT_THROW(Evaluate(in, {}), InputError);
  in.truth_lines = {{Vec2(0, 0), Vec2(0, 0)}};
  EXPECT_THROW(Evaluate(in, {}), InputError);
}

TEST(VectorIo, NumberLists) {
  EXPECT_EQ(ParseNumberList("[1, 2.5, -3e1]"), std::vector<double>({1, 2.5, -30}));
  EXPECT_EQ(ParseNumberList("10,20"), std::vector<double>({10, 20}));
  EXPECT_EQ(ParseNumberList(" 10 20 "), std::vector<double>({10, 20}));
  EXPECT_TRUE(ParseNumberList("[]").empty());
  EXPECT_TRUE(ParseNumberList("").empty());
  EXPECT_THROW(ParseNumberList("[1, 2"), InputError);
  EXPECT_THROW(ParseNumberList("1,,2"), InputError);
  EXPECT_THROW(ParseNumberList("1, 2,"), InputError);
  EXPECT_THROW(ParseNumberList("north"), InputError);
}

// The SpaceNet Vegas truth against itself: everything matches.
TEST(EvaluateFiles, VegasTruthAgainstItself) {
  SURVEY_REQUIRE_DATA(roads, "vegas/vegas_img0_roads.geojson");
  EvaluationOptions o;
  o.pred_junctions_from_lines = true;
  const auto t0 = std::chrono::steady_clock::now();
  const EvaluationReport r = EvaluateFiles({roads, roads, ""}, o);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("vegas truth vs itself: %.3f s\n", s);  // a report, not an assertion
  EXPECT_EQ(r.truth_lines, 38);
  EXPECT_GT(r.centrelines.truth_length_m, 1000.0);
  EXPECT_NEAR(r.centrelines.completeness, 1.0, 1e-12);
  EXPECT_NEAR(r.centrelines.correctness, 1.0, 1e-12);
  EXPECT_NEAR(r.centrelines.quality, 1.0, 1e-12);
  EXPECT_NEAR(r.apls.apls, 1.0, 1e-9);
  EXPECT_GT(r.apls.gt_to_prop.paths, 1000);
  EXPECT_GT(r.junctions.truth_count, 10);
  EXPECT_DOUBLE_EQ(r.junctions.precision, 1.0);
  EXPECT_DOUBLE_EQ(r.junctions.recall, 1.0);
  EXPECT_NEAR(r.junctions.median_azimuth_error_deg, 0.0, 1e-9);
}

// CosmiQ/apls's own Vegas img0 proposal (its sample WKT submission, in
// tests/data) against the SpaceNet truth, whose features 7 and 20 share a
// 2.55 m segment. The reference's duplicate handling cuts it out of the
// truth (2 edges removed) and costs 0.094 APLS; with one copy kept the score
// is that of keeping both. Figures measured here (the reference itself could
// not be run on this machine), asserted to +-0.002.
TEST(EvaluateFiles, VegasProposalDuplicateTruthSegment) {
  SURVEY_REQUIRE_DATA(roads, "vegas/vegas_img0_roads.geojson");
  const std::string prop =
      std::string(SURVEY_SOURCE_DIR) + "/tests/data/vegas_img0_albu_proposal.geojson";
  EvaluationOptions o;
  const EvaluationReport reference = EvaluateFiles({prop, roads, ""}, o);
  EXPECT_EQ(reference.truth_removed_duplicates, 2);
  EXPECT_EQ(reference.pred_removed_duplicates, 0);
  EXPECT_NEAR(reference.apls.gt_to_prop.score, 0.777, 0.002);
  EXPECT_NEAR(reference.apls.prop_to_gt.score, 0.687, 0.002);
  EXPECT_NEAR(reference.apls.apls, 0.730, 0.002);
  o.apls.duplicates = DuplicateEdges::kKeepOne;
  const EvaluationReport one = EvaluateFiles({prop, roads, ""}, o);
  EXPECT_EQ(one.truth_removed_duplicates, 1);
  EXPECT_NEAR(one.apls.gt_to_prop.score, 0.850, 0.002);
  EXPECT_NEAR(one.apls.prop_to_gt.score, 0.800, 0.002);
  EXPECT_NEAR(one.apls.apls, 0.824, 0.002);
  o.apls.duplicates = DuplicateEdges::kKeepAll;
  EXPECT_NEAR(EvaluateFiles({prop, roads, ""}, o).apls.apls, one.apls.apls, 1e-9);
  // The truth against itself loses the same segment on both sides: 1.
  o.apls.duplicates = DuplicateEdges::kRemoveAll;
  EXPECT_NEAR(EvaluateFiles({roads, roads, ""}, o).apls.apls, 1.0, 1e-9);
}

}  // namespace
}  // namespace survey::eval

// Runs the real `survey eval`: exit codes, one-line errors, JSON output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "cli_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

// Truth: a T of two roads near Joplin (lon/lat). Prediction: the same T moved
// 1e-5 deg east and north (0.89 m, 1.11 m) as one MultiLineString, and its
// junction point.
void WriteInputs(const TempDir& tmp) {
  std::ofstream(tmp.Path("truth.geojson")) << R"({"type": "FeatureCollection", "features": [
{"type": "Feature", "properties": {}, "geometry": {"type": "LineString",
 "coordinates": [[-94.5500, 37.0700], [-94.5480, 37.0700], [-94.5460, 37.0700]]}},
{"type": "Feature", "properties": {}, "geometry": {"type": "LineString",
 "coordinates": [[-94.5480, 37.0700], [-94.5480, 37.0720]]}}]})";
  std::ofstream(tmp.Path("pred.geojson")) << R"({"type": "FeatureCollection", "features": [
{"type": "Feature", "properties": {"n_branches": 3, "branch_azimuths_deg": [0, 90, 270]},
 "geometry": {"type": "Point", "coordinates": [-94.54799, 37.07001]}},
{"type": "Feature", "properties": {}, "geometry": {"type": "MultiLineString",
 "coordinates": [[[-94.54999, 37.07001], [-94.54599, 37.07001]],
                 [[-94.54799, 37.07001], [-94.54799, 37.07201]]]}}]})";
}

// The first number value of "key" in a JSON text (NaN if none; an object
// value such as "apls": {...} is passed over).
double Number(const std::string& json, const std::string& key) {
  const std::string quoted = "\"" + key + "\":";
  for (size_t at = json.find(quoted); at != std::string::npos; at = json.find(quoted, at + 1)) {
    const char* begin = json.c_str() + at + quoted.size();
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (end != begin) return v;
  }
  return std::nan("");
}

TEST(EvalCli, ReportsJson) {
  TempDir tmp;
  WriteInputs(tmp);
  CliResult r = RunSurvey(
      "eval --pred " + tmp.Path("pred.geojson") + " --truth " + tmp.Path("truth.geojson"), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* key : {"junctions",
                          "centrelines",
                          "apls",
                          "parameters",
                          "gt_to_prop",
                          "prop_to_gt",
                          "control_points_gt",
                          "completeness",
                          "correctness",
                          "quality",
                          "precision",
                          "recall",
                          "branch_count_agreement"}) {
    EXPECT_NE(r.out.find(std::string("\"") + key + "\""), std::string::npos) << key;
  }
  // The prediction is 1.42 m off: all matched at 3 m, the junction (derived
  // from the truth) found with 3 branches.
  EXPECT_NEAR(Number(r.out, "completeness"), 1.0, 1e-9);
  EXPECT_NEAR(Number(r.out, "recall"), 1.0, 1e-9);
  EXPECT_NEAR(Number(r.out, "branch_count_agreement"), 1.0, 1e-9);
  EXPECT_GT(Number(r.out, "apls"), 0.9);
  EXPECT_NE(r.err.find("eval: "), std::string::npos);  // the summary line

  // --report writes the same JSON to a file; --quiet silences stderr.
  r = RunSurvey("eval -q --pred " + tmp.Path("pred.geojson") + " --truth " +
                    tmp.Path("truth.geojson") + " --buffer-m 0.5 --report " +
                    tmp.Path("report.json"),
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_TRUE(r.err.empty());
  const std::string report = Slurp(tmp.Path("report.json"));
  EXPECT_NEAR(Number(report, "buffer_m"), 0.5, 1e-12);
  // 0.89 m and 1.11 m > 0.5 m: only the 1 m of the truth's stem that crosses
  // the predicted through road (y in [0.61, 1.61] m) is matched, of 578 m.
  EXPECT_NEAR(Number(report, "completeness"), 1.0 / 578.0, 0.0002);
}

TEST(EvalCli, ErrorsExitWithOneLine) {
  TempDir tmp;
  WriteInputs(tmp);
  CliResult r = RunSurvey(
      "eval --pred " + tmp.Path("missing.geojson") + " --truth " + tmp.Path("truth.geojson"), tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "missing.geojson: no such file");

  // Truth with only a point: no centrelines.
  r = RunSurvey("eval --pred " + tmp.Path("pred.geojson") + " --truth " + tmp.Path("pred.geojson"),
                tmp);
  EXPECT_EQ(r.exit_code, 0) << "the prediction file has lines too: " << r.err;
  std::ofstream(tmp.Path("points.geojson"))
      << R"({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {},
 "geometry": {"type": "Point", "coordinates": [-94.548, 37.07]}}]})";
  r = RunSurvey(
      "eval --pred " + tmp.Path("pred.geojson") + " --truth " + tmp.Path("points.geojson"), tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "no line features");

  r = RunSurvey("eval --pred " + tmp.Path("pred.geojson") + " --truth " +
                    tmp.Path("truth.geojson") + " --apls-snap-m 0",
                tmp);
  EXPECT_EQ(r.exit_code, 2);
  ExpectOneErrorLine(r, "--apls-snap-m");

  r = RunSurvey("eval --pred " + tmp.Path("pred.geojson"), tmp);
  EXPECT_EQ(r.exit_code, 2);
  ExpectOneErrorLine(r, "truth");

  r = RunSurvey("eval --pred " + tmp.Path("pred.geojson") + " --truth " +
                    tmp.Path("truth.geojson") + " --report " + tmp.Path("no/such/dir/r.json"),
                tmp);
  EXPECT_EQ(r.exit_code, 5);
  ExpectOneErrorLine(r, "r.json: cannot write");
}

// --apls-duplicates: a truth whose two lines share a segment (the T's stem
// doubles back along the through road for 2 vertices) is cut there by
// default, as the CosmiQ reference does, and whole with keep-one.
TEST(EvalCli, AplsDuplicates) {
  TempDir tmp;
  WriteInputs(tmp);
  std::ofstream(tmp.Path("dup.geojson")) << R"({"type": "FeatureCollection", "features": [
{"type": "Feature", "properties": {}, "geometry": {"type": "LineString",
 "coordinates": [[-94.5500, 37.0700], [-94.5480, 37.0700], [-94.5470, 37.0700],
                 [-94.5460, 37.0700]]}},
{"type": "Feature", "properties": {}, "geometry": {"type": "LineString",
 "coordinates": [[-94.5470, 37.0700], [-94.5480, 37.0700], [-94.5480, 37.0720]]}}]})";
  const std::string args =
      "eval -q --pred " + tmp.Path("pred.geojson") + " --truth " + tmp.Path("dup.geojson");
  CliResult reference = RunSurvey(args, tmp);
  ASSERT_EQ(reference.exit_code, 0) << reference.err;
  EXPECT_NE(reference.out.find("\"apls_duplicates\": \"remove-all\""), std::string::npos);
  EXPECT_EQ(Number(reference.out, "removed_duplicates_gt"), 2.0);
  CliResult fixed = RunSurvey(args + " --apls-duplicates keep-one", tmp);
  ASSERT_EQ(fixed.exit_code, 0) << fixed.err;
  EXPECT_EQ(Number(fixed.out, "removed_duplicates_gt"), 1.0);
  EXPECT_GT(Number(fixed.out, "apls"), 0.9);
  EXPECT_LT(Number(reference.out, "apls"), Number(fixed.out, "apls") - 0.1);

  CliResult bad = RunSurvey(args + " --apls-duplicates some", tmp);
  EXPECT_EQ(bad.exit_code, 2);
  ExpectOneErrorLine(bad, "--apls-duplicates");
}

// One far-away feature (here a line across the antimeridian) would move the
// tangent plane away from everything else: refused with exit 3, naming the
// file and the feature, and no report written.
TEST(EvalCli, FarAwayFeatureIsRefused) {
  TempDir tmp;
  WriteInputs(tmp);
  std::ofstream(tmp.Path("far.geojson")) << R"({"type": "FeatureCollection", "features": [
{"type": "Feature", "properties": {}, "geometry": {"type": "MultiLineString",
 "coordinates": [[[-94.54999, 37.07001], [-94.54599, 37.07001]],
                 [[-94.54799, 37.07001], [-94.54799, 37.07201]]]}},
{"type": "Feature", "properties": {}, "geometry": {"type": "LineString",
 "coordinates": [[179.99, -16.5], [-179.99, -16.5]]}}]})";
  const CliResult r =
      RunSurvey("eval --pred " + tmp.Path("far.geojson") + " --truth " + tmp.Path("truth.geojson") +
                    " --report " + tmp.Path("report.json"),
                tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "far.geojson: feature 1 at (179.99, -16.5)");
  EXPECT_NE(r.err.find("within 100 km"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(tmp.Path("report.json")).good());
}

TEST(EvalCli, HelpStatesTheDefinitions) {
  TempDir tmp;
  const CliResult r = RunSurvey("eval --help", tmp);
  EXPECT_EQ(r.exit_code, 0);
  for (const char* text : {"precision = matched/predicted",
                           "completeness =",
                           "correctness =",
                           "TP/(TP+FP+FN)",
                           "harmonic mean",
                           "1 - min(1, |L - L'|/L)"}) {
    EXPECT_NE(r.out.find(text), std::string::npos) << text;
  }
  EXPECT_NE(RunSurvey("--help", tmp).out.find("eval"), std::string::npos);
}

}  // namespace
}  // namespace survey::testing

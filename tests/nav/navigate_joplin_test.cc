// The real-imagery figure of issue 12, as floors: a store from Joplin 2009
// (default model) and a flight over Joplin 2011 along the strip and half way
// back (2.1 km at 25 m/s, 200 m AGL, 640x480, 60 degrees). Floors under the measured
// figures (README "Navigation"): no false fix, fixes found, the aided error
// bounded far below the unaided drift.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <regex>
#include <string>

#include "cli_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

double JsonNumber(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\": ([-0-9.e]+)");
  std::smatch m;
  return std::regex_search(json, m, re) ? std::stod(m[1]) : NAN;
}

TEST(NavigateJoplin, FlightOverTwentyElevenAgainstTheTwoThousandNineStore) {
  SURVEY_REQUIRE_DATA(y2009, "joplin/joplin_2009_utm15n.tif");
  SURVEY_REQUIRE_DATA(y2011, "joplin/joplin_2011_utm15n.tif");
  TempDir tmp;
  const std::string db = tmp.Path("joplin2009.gpkg");
  CliResult r = RunSurvey(
      "ingest --quiet --db " + db + " --survey joplin-2009 --date 2009-06-01 " + y2009, tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Along the strip and back: (-580, 120) -> (580, 120) -> (580, -120) ->
  // (-100, -120) metres east/north of (-94.5014, 37.06368).
  const double lat0 = 37.06368, lon0 = -94.5014;
  const double m_per_deg_lon = 111320.0 * std::cos(lat0 * M_PI / 180.0);
  std::string waypoints;
  const double corners[][2] = {{-580, 120}, {580, 120}, {580, -120}, {-100, -120}};
  for (const auto& c : corners) {
    char buf[96];
    std::snprintf(buf,
                  sizeof(buf),
                  "%s{\"lon\": %.7f, \"lat\": %.7f}",
                  waypoints.empty() ? "" : ", ",
                  lon0 + c[0] / m_per_deg_lon,
                  lat0 + c[1] / 111000.0);
    waypoints += buf;
  }
  const std::string plan = tmp.Path("plan.json");
  {
    std::FILE* f = std::fopen(plan.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f,
                 "{\"name\": \"joplin-loop\", \"seed\": 7, \"waypoints\": [%s], "
                 "\"altitude_agl_m\": 200, \"speed_mps\": 25, \"max_bank_deg\": 45, "
                 "\"camera\": {\"width_px\": 640, \"height_px\": 480, \"hfov_deg\": 60}}",
                 waypoints.c_str());
    std::fclose(f);
  }
  r = RunSurvey("fly --quiet --no-report --json --db " + db + " --ortho " + y2011 + " --plan " +
                    plan + " --out " + tmp.Path("out"),
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double rmse = JsonNumber(r.out, "horizontal_rmse_m");
  const double max_error = JsonNumber(r.out, "horizontal_max_error_m");
  const double fixes = JsonNumber(r.out, "fixes");
  const double false_fixes = JsonNumber(r.out, "false_fixes");
  const double unaided = JsonNumber(r.out, "unaided_max_drift_m");
  std::printf("Joplin loop: RMSE %.2f m, max %.2f m, %g fixes, %g false, unaided %.0f m\n",
              rmse,
              max_error,
              fixes,
              false_fixes,
              unaided);
  EXPECT_EQ(false_fixes, 0.0);
  // Measured 2026-12-25 (lane rule, branch navjoplin): 24 fixes, RMSE 18.68
  // m, max 38.44 m (2026-12-21: 19, 22.3, 43.0). The 70 degree camera
  // gave 27 fixes, 7 false here (README "Navigation"). After the merges of
  // the pose clone and split crossings: 25 fixes, 18.35 m, 40.42 m.
  EXPECT_GE(fixes, 20.0);
  EXPECT_LT(rmse, 22.0);
  EXPECT_LT(max_error, 45.0);
  EXPECT_GT(unaided, 2.0 * max_error);
}

}  // namespace
}  // namespace survey::testing

// survey flight-sim through the real binary: outputs, JSON summary, one-line
// errors and exit codes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "survey/flight/recording.h"
#include "survey/geo/georegistration.h"
#include "survey/raster/raster.h"
#include "survey/util/error.h"

#include "cli_support.h"

namespace survey {
namespace {

using testing::ExpectOneErrorLine;
using testing::RunSurvey;

struct Files {
  std::string ortho, plan, camera;
};

std::string Waypoint(const geo::Georegistration& g, double col, double row) {
  const geo::Geodetic p = g.GeodeticFromPixel({col, row});
  return StrCat(
      "{\"lon\": ", std::to_string(p.lon_deg), ", \"lat\": ", std::to_string(p.lat_deg), "}");
}

Files MakeFiles(const testing::TempDir& tmp, double far_col = 900) {
  Files f{tmp.Path("ortho.tif"), tmp.Path("plan.json"), tmp.Path("camera.json")};
  const raster::GeoRef georef = raster::GeoRef::FromEpsg(32615, 362000.0, 4105000.0, 1.0);
  cv::Mat3b image(600, 1000);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
  raster::WriteGeoTiff(f.ortho, image, georef);
  const geo::Georegistration g(georef);
  std::ofstream(f.plan) << "{\"name\": \"cli\", \"waypoints\": [" << Waypoint(g, 100, 300) << ", "
                        << Waypoint(g, far_col, 300)
                        << "], \"altitude_agl_m\": 100, \"speed_mps\": 40, \"max_bank_deg\": 30}";
  std::ofstream(f.camera) << R"({"width_px": 128, "height_px": 96, "hfov_deg": 60})";
  return f;
}

TEST(FlightSimCli, WritesARecordingAndASummary) {
  testing::TempDir tmp;
  const Files f = MakeFiles(tmp);
  const auto r = RunSurvey(StrCat("flight-sim --ortho ",
                                  f.ortho,
                                  " --plan ",
                                  f.plan,
                                  " --camera ",
                                  f.camera,
                                  " --out ",
                                  tmp.Path("rec"),
                                  " --seed 3 --json"),
                           tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"length_km\": 0.8"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"frames\": 101"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("flight-sim: 100%"), std::string::npos) << r.err;
  const flight::Recording rec = flight::ReadRecording(tmp.Path("rec"));
  EXPECT_EQ(rec.frames.size(), 101u);
  EXPECT_EQ(rec.camera.width_px, 128);
  EXPECT_EQ(rec.meta.seed, 3u);
  EXPECT_EQ(rec.meta.name, "cli");
}

TEST(FlightSimCli, ErrorsAreOneLineWithTheirExitCode) {
  testing::TempDir tmp;
  const Files f = MakeFiles(tmp, 1500);  // the second waypoint is off the imagery
  const std::string out = " --out " + tmp.Path("rec");
  auto r = RunSurvey(StrCat("flight-sim --ortho ", f.ortho, " --plan ", f.plan, out), tmp);
  EXPECT_EQ(r.exit_code, kExitInput);
  ExpectOneErrorLine(r, "waypoint 1 ");
  EXPECT_FALSE(std::filesystem::exists(tmp.Path("rec")));

  std::ofstream(tmp.Path("bad.json")) << R"({"waypoints": [], "speed": 3})";
  r = RunSurvey(StrCat("flight-sim --ortho ", f.ortho, " --plan ", tmp.Path("bad.json"), out), tmp);
  EXPECT_EQ(r.exit_code, kExitInput);
  ExpectOneErrorLine(r, "bad.json: field \"waypoints\"");

  std::ofstream(tmp.Path("cam.json")) << R"({"width_px": 128, "height_px": 96, "fx_px": 0,
      "fy_px": 100, "cx_px": 64, "cy_px": 48})";
  const Files good = MakeFiles(tmp);
  r = RunSurvey(StrCat("flight-sim --ortho ",
                       good.ortho,
                       " --plan ",
                       good.plan,
                       " --camera ",
                       tmp.Path("cam.json"),
                       out),
                tmp);
  EXPECT_EQ(r.exit_code, kExitInput);
  ExpectOneErrorLine(r, "cam.json: camera fx_px and fy_px must be finite and > 0");

  r = RunSurvey(StrCat("flight-sim --ortho ", tmp.Path("missing.tif"), " --plan ", good.plan, out),
                tmp);
  EXPECT_EQ(r.exit_code, kExitInput);
  ExpectOneErrorLine(r, "missing.tif");

  r = RunSurvey(StrCat("flight-sim --ortho ", good.ortho, " --plan ", good.plan), tmp);
  EXPECT_EQ(r.exit_code, kExitUsage);
  r = RunSurvey(StrCat("flight-sim --ortho ", good.ortho, " --plan ", good.plan, out, " --seed -3"),
                tmp);
  EXPECT_EQ(r.exit_code, kExitUsage);
  ExpectOneErrorLine(r, "--seed: must be >= 0");
}

}  // namespace
}  // namespace survey

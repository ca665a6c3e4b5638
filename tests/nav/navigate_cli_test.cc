// survey fly and survey navigate through the real binary: a short flight over
// a generated scene, its outputs, and the bad inputs of issue 12 (one error
// line, exit code 3).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli/ingest_cli_support.h"
#include "cli_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

namespace fs = std::filesystem;

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

std::vector<double> Extent(const std::string& info_json) {
  const std::regex re("\"extent\": \\[([-0-9.e]+),([-0-9.e]+),([-0-9.e]+),([-0-9.e]+)\\]");
  std::smatch m;
  if (!std::regex_search(info_json, m, re)) return {};
  return {std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4])};
}

std::string Plan(double lon0, double lat0, double lon1, double lat1, const std::string& extra) {
  char buf[512];
  std::snprintf(buf,
                sizeof(buf),
                "{\"name\": \"cli\", \"seed\": 3, \"waypoints\": [{\"lon\": %.7f, \"lat\": %.7f}, "
                "{\"lon\": %.7f, \"lat\": %.7f}], \"altitude_agl_m\": 120, %s\"max_bank_deg\": 30, "
                "\"camera\": {\"width_px\": 320, \"height_px\": 240, \"hfov_deg\": 60}}",
                lon0,
                lat0,
                lon1,
                lat1,
                extra.c_str());
  return buf;
}

// Rewrites imu.csv of a recording with `edit` applied to its data rows.
void EditImu(const std::string& dir, const std::function<void(std::vector<std::string>&)>& edit) {
  std::ifstream in(dir + "/imu.csv");
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> rows;
  while (std::getline(in, line)) rows.push_back(line);
  in.close();
  edit(rows);
  std::ofstream out(dir + "/imu.csv");
  out << header << "\n";
  for (const auto& r : rows) out << r << "\n";
}

TEST(NavigateCli, FliesAShortFlightAndRefusesBadInput) {
  TempDir tmp;
  SynthScene(tmp, "scene", 500.0, 400.0);
  const std::string model = TrainSynthModel(tmp, "scene");
  const std::string db = tmp.Path("scene.gpkg");
  CliResult r = RunSurvey("ingest --quiet --db " + db + " --survey y1 --date 2009-01-01 --model " +
                              model + " " + tmp.Path("scene/year1.tif"),
                          tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSurvey("info --db " + db, tmp);
  const std::vector<double> e = Extent(r.out);
  ASSERT_EQ(e.size(), 4u) << r.out;
  const double lat = 0.5 * (e[1] + e[3]);
  const double lon0 = e[0] + 0.3 * (e[2] - e[0]), lon1 = e[0] + 0.7 * (e[2] - e[0]);
  const std::string ortho = tmp.Path("scene/year1.tif");

  // A good flight: outputs written, the summary on stdout.
  WriteText(tmp.Path("plan.json"), Plan(lon0, lat, lon1, lat, "\"speed_mps\": 30, "));
  const std::string fly_args = "fly --db " + db + " --ortho " + ortho + " --model " + model +
                               " --no-report --quiet --json --plan ";
  r = RunSurvey(fly_args + tmp.Path("plan.json") + " --out " + tmp.Path("out"), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"horizontal_rmse_m\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"false_fixes\""), std::string::npos);
  // Floors under this flight's figures (34 frames over year 1 with year 1's
  // store; main at c4410c0: 13 fixes, 0 false, RMSE 2.97 m, max 4.85 m), so a
  // matcher or filter regression fails here too.
  auto number = [&](const std::string& key) {
    const std::regex re("\"" + key + "\": ([-0-9.e]+)");
    std::smatch m;
    return std::regex_search(r.out, m, re) ? std::stod(m[1]) : NAN;
  };
  EXPECT_EQ(number("false_fixes"), 0.0) << r.out;
  EXPECT_GE(number("fixes"), 8.0) << r.out;
  EXPECT_LT(number("horizontal_max_error_m"), 10.0) << r.out;
  for (const char* f : {"nav.csv", "matches.csv", "summary.json", "recording/imu.csv"}) {
    EXPECT_TRUE(fs::exists(tmp.Path(std::string("out/") + f))) << f;
  }
  const std::string nav = Slurp(tmp.Path("out/nav.csv"));
  EXPECT_EQ(nav.rfind("frame,t_s,true_n_m", 0), 0u);
  EXPECT_GT(std::count(nav.begin(), nav.end(), '\n'), 10);

  // navigate on the recording it wrote, the recording's own imu.csv and camera.
  const std::string rec = tmp.Path("out/recording");
  r = RunSurvey("navigate --db " + db + " --frames " + rec + " --imu " + rec +
                    "/imu.csv --camera " + rec + "/camera.json --model " + model +
                    " --no-report --quiet --out " + tmp.Path("nav2"),
                tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;

  // The same recording against a ship file of the store: opened through the
  // aircraft's open path (store::OpenShipFile), so the same fixes, and a ship
  // file changed after it was written is refused before the flight.
  const std::string ship = tmp.Path("scene_ship.gpkg");
  r = RunSurvey("ship --quiet --db " + db + " --latest -o " + ship + " --bbox " +
                    std::to_string(e[0] - 0.01) + " " + std::to_string(e[1] - 0.01) + " " +
                    std::to_string(e[2] + 0.01) + " " + std::to_string(e[3] + 0.01),
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string navigate_ship = "navigate --db " + ship + " --frames " + rec + " --model " +
                                    model + " --no-report --quiet --json --out ";
  r = RunSurvey(navigate_ship + tmp.Path("nav_ship"), tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GE(number("fixes"), 8.0) << r.out;
  EXPECT_EQ(number("false_fixes"), 0.0) << r.out;
  {
    std::fstream f(ship, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(0, std::ios::end);
    const std::streamoff size = f.tellg();
    f.seekg(size / 2);
    char c = 0;
    f.read(&c, 1);
    c = static_cast<char>(c ^ 0x01);
    f.seekp(size / 2);
    f.write(&c, 1);
  }
  r = RunSurvey(navigate_ship + tmp.Path("nav_tampered"), tmp);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  ExpectOneErrorLine(r, ship);
  EXPECT_FALSE(fs::exists(tmp.Path("nav_tampered")));

  // A plan outside the store's extent.
  const double away = 0.05;  // degrees, about 5 km
  WriteText(tmp.Path("far.json"),
            Plan(lon0 + away, lat + away, lon1 + away, lat + away, "\"speed_mps\": 30, "));
  r = RunSurvey(fly_args + tmp.Path("far.json") + " --out " + tmp.Path("far"), tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "outside the extent");

  // Missing and non-numeric plan fields.
  WriteText(tmp.Path("nospeed.json"), Plan(lon0, lat, lon1, lat, ""));
  r = RunSurvey(fly_args + tmp.Path("nospeed.json") + " --out " + tmp.Path("o1"), tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "speed_mps");
  WriteText(tmp.Path("text.json"), Plan(lon0, lat, lon1, lat, "\"speed_mps\": \"fast\", "));
  r = RunSurvey(fly_args + tmp.Path("text.json") + " --out " + tmp.Path("o2"), tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "speed_mps");

  // Impossible intrinsics.
  WriteText(tmp.Path("cam.json"),
            "{\"width_px\": 320, \"height_px\": 240, \"fx_px\": -100, \"fy_px\": 100, "
            "\"cx_px\": 160, \"cy_px\": 120}");
  r = RunSurvey(fly_args + tmp.Path("plan.json") + " --camera " + tmp.Path("cam.json") + " --out " +
                    tmp.Path("o3"),
                tmp);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  ExpectOneErrorLine(r, "fx_px");

  // An IMU file with a gap, and with time going back.
  const std::string nav_args = "navigate --db " + db + " --model " + model +
                               " --no-report --quiet --out " + tmp.Path("o4") + " --frames ";
  fs::copy(rec, tmp.Path("gap"), fs::copy_options::recursive);
  EditImu(tmp.Path("gap"), [](auto& rows) { rows.erase(rows.begin() + 100, rows.begin() + 110); });
  r = RunSurvey(nav_args + tmp.Path("gap"), tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "imu.csv");
  fs::copy(rec, tmp.Path("back"), fs::copy_options::recursive);
  EditImu(tmp.Path("back"), [](auto& rows) { std::swap(rows[200], rows[201]); });
  r = RunSurvey(nav_args + tmp.Path("back"), tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "imu.csv");

  // A store that is not a survey store.
  WriteText(tmp.Path("not_a_store.gpkg"), "this is not a database\n");
  r = RunSurvey("navigate --db " + tmp.Path("not_a_store.gpkg") + " --frames " + rec +
                    " --no-report --quiet --out " + tmp.Path("o5"),
                tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "not_a_store.gpkg");
}

}  // namespace
}  // namespace survey::testing

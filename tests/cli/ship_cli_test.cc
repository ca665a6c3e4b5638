// survey ship and survey verify as processes: exit codes, one error line,
// nothing left behind, the source store unchanged.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "survey/store/ship_file.h"
#include "survey/store/store.h"
#include "survey/util/sha256.h"

#include "cli_support.h"
#include "export/ship_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

class ShipCli : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = tmp_.Path("grid.gpkg");
    MakeGridStore(store_);
    store_sha256_ = Sha256OfFile(store_);
    // The flight track: the grid's diagonal.
    const store::LonLat a = GridPoint(1, 1), b = GridPoint(10, 10);
    track_ = tmp_.Path("track.geojson");
    std::ofstream(track_) << "{\"type\":\"FeatureCollection\",\"features\":[{\"type\":\"Feature\","
                             "\"properties\":{},\"geometry\":{\"type\":\"LineString\","
                             "\"coordinates\":[["
                          << std::setprecision(15) << a.lon_deg << "," << a.lat_deg << "],["
                          << b.lon_deg << "," << b.lat_deg << "]]}}]}";
  }
  void TearDown() override { EXPECT_EQ(Sha256OfFile(store_), store_sha256_); }

  std::string Ship(const std::string& output, const std::string& more) const {
    return "ship --db " + store_ + " -o " + output + " " + more;
  }
  std::string BoxArgs(double i0, double j0, double i1, double j1) const {
    const store::LonLat a = GridPoint(i0, j0), b = GridPoint(i1, j1);
    std::ostringstream s;
    s << std::setprecision(15) << "--bbox " << a.lon_deg << " " << a.lat_deg << " " << b.lon_deg
      << " " << b.lat_deg;
    return s.str();
  }
  void ExpectNothing(const std::string& output) const {
    EXPECT_FALSE(std::filesystem::exists(output));
    EXPECT_FALSE(std::filesystem::exists(output + ".partial"));
    EXPECT_FALSE(std::filesystem::exists(store::ShipManifestPath(output)));
  }

  TempDir tmp_;
  std::string store_, store_sha256_, track_;
};

TEST_F(ShipCli, CorridorShipsVerifiesAndAnswersQueries) {
  const std::string ship = tmp_.Path("corridor.gpkg");
  CliResult r = RunSurvey(Ship(ship, "--corridor " + track_ + " --buffer-m 120 --latest"), tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("B per intersection"), std::string::npos) << r.err;
  r = RunSurvey("verify " + ship, tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"format\": \"survey-ship-manifest\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"kind\":\"corridor\""), std::string::npos) << r.out;
  // GDAL's GeoPackage validator accepts it (when installed).
  const std::string validator =
      "/usr/lib/python3/dist-packages/osgeo_utils/samples/validate_gpkg.py";
  if (std::filesystem::exists(validator)) {
    const std::string cmd =
        "/usr/bin/python3 " + validator + " " + ship + " > " + tmp_.Path("validate.txt") + " 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << Slurp(tmp_.Path("validate.txt"));
  }
  // survey query and info read a ship file as a store.
  r = RunSurvey("info --db " + ship, tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const store::LonLat c = GridPoint(5, 5);
  std::ostringstream ellipse;
  ellipse << std::setprecision(15) << "--ellipse " << c.lon_deg << " " << c.lat_deg
          << " 1111 1111 0 3 --format json";
  const CliResult from_ship = RunSurvey("query --db " + ship + " " + ellipse.str(), tmp_);
  const CliResult from_store =
      RunSurvey("query --db " + store_ + " --survey year2 " + ellipse.str(), tmp_);
  ASSERT_EQ(from_ship.exit_code, 0) << from_ship.err;
  ASSERT_EQ(from_store.exit_code, 0) << from_store.err;
  EXPECT_EQ(from_ship.out.substr(0, from_ship.out.find('\n', 20)),
            from_store.out.substr(0, from_store.out.find('\n', 20)));  // the same count
  // A ship file is refused as a source and for writing.
  r = RunSurvey(
      "ship --db " + ship + " -o " + tmp_.Path("again.gpkg") + " --latest " + BoxArgs(0, 0, 3, 3),
      tmp_);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "a ship file; ship from the full store");
}

TEST_F(ShipCli, VerifyRefusesModifiedAndTruncatedFiles) {
  const std::string ship = tmp_.Path("ship.gpkg");
  ASSERT_EQ(RunSurvey(Ship(ship, "--survey year1 " + BoxArgs(0, 0, 5, 5)), tmp_).exit_code, 0);
  const std::string bytes = Slurp(ship);
  {
    std::string flipped = bytes;
    flipped[flipped.size() / 2] ^= 0x01;
    std::ofstream(ship, std::ios::binary) << flipped;
  }
  CliResult r = RunSurvey("verify " + ship, tmp_);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "(modified): refused");
  std::ofstream(ship, std::ios::binary) << bytes.substr(0, bytes.size() - 1024);
  r = RunSurvey("verify " + ship, tmp_);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "truncated or extended");
  std::ofstream(ship, std::ios::binary) << bytes;
  EXPECT_EQ(RunSurvey("verify -q " + ship, tmp_).exit_code, 0);
  std::filesystem::remove(store::ShipManifestPath(ship));
  r = RunSurvey("verify " + ship, tmp_);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "no manifest");
}

TEST_F(ShipCli, BadInputsExitWithTheirCodesAndLeaveNothing) {
  const std::string out = tmp_.Path("out.gpkg");
  struct Case {
    std::string args;
    int exit_code;
    std::string fragment;
  };
  const std::vector<Case> cases = {
      {Ship(out, "--latest " + BoxArgs(20, 20, 21, 21)), 3, "nothing to ship"},
      {Ship(out, "--survey year9 " + BoxArgs(0, 0, 3, 3)), 3, "no survey named 'year9'"},
      {Ship(out, "--stable 3 " + BoxArgs(0, 0, 3, 3)), 2, "K must be in [1, 2]"},
      {Ship(out, "--latest"), 2, "one region"},
      {Ship(out, BoxArgs(0, 0, 3, 3)), 2, "choose the surveys"},
      {Ship(out, "--latest --corridor " + track_), 2, "--buffer-m"},
      {Ship(out, "--latest --bbox 10 10 0 0"), 2, "lon_min <= lon_max"},
      {Ship("/proc/ship.gpkg", "--latest " + BoxArgs(0, 0, 3, 3)), 5, "/proc/ship.gpkg"},
      {Ship(tmp_.Path("no/dir/ship.gpkg"), "--latest " + BoxArgs(0, 0, 3, 3)), 5, "no/dir"},
      {"ship --db " + tmp_.Path("missing.gpkg") + " -o " + out + " --latest " + BoxArgs(0, 0, 3, 3),
       3,
       "no such store"},
  };
  for (const Case& c : cases) {
    const CliResult r = RunSurvey(c.args, tmp_);
    EXPECT_EQ(r.exit_code, c.exit_code) << c.args << "\n" << r.err;
    ExpectOneErrorLine(r, c.fragment);
    ExpectNothing(out);
  }
  ExpectNothing("/proc/ship.gpkg");
  // An existing target: refused without --overwrite, untouched.
  { std::ofstream(out) << "not mine"; }
  CliResult r = RunSurvey(Ship(out, "--latest " + BoxArgs(0, 0, 3, 3)), tmp_);
  EXPECT_EQ(r.exit_code, 5);
  ExpectOneErrorLine(r, "exists; pass --overwrite");
  EXPECT_EQ(Slurp(out), "not mine");
  EXPECT_FALSE(std::filesystem::exists(store::ShipManifestPath(out)));
  r = RunSurvey(Ship(out, "--latest --overwrite -q " + BoxArgs(0, 0, 3, 3)), tmp_);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(RunSurvey("verify -q " + out, tmp_).exit_code, 0);
}

}  // namespace
}  // namespace survey::testing

// survey ship and survey verify as processes: exit codes, one error line,
// nothing left behind, the source store unchanged.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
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

class ShipCli : public GridStoreTest {
 protected:
  void SetUp() override {
    GridStoreTest::SetUp();
    // The flight track: the grid's diagonal.
    const store::LonLat a = GridPoint(1, 1), b = GridPoint(10, 10);
    track_ = tmp_.Path("track.geojson");
    std::ofstream(track_) << "{\"type\":\"FeatureCollection\",\"features\":[{\"type\":\"Feature\","
                             "\"properties\":{},\"geometry\":{\"type\":\"LineString\","
                             "\"coordinates\":[["
                          << std::setprecision(15) << a.lon_deg << "," << a.lat_deg << "],["
                          << b.lon_deg << "," << b.lat_deg << "]]}}]}";
  }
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
    EXPECT_EQ(testing::TemporariesOf(output), 0);
    EXPECT_FALSE(std::filesystem::exists(store::ShipManifestPath(output)));
  }

  std::string track_;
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

// Seeded SIGKILL trials of the `survey ship` process (issue 15: 20 of 20):
// each kill, at a pseudo-random moment over 1.1 times an uninterrupted run,
// leaves the target absent or one that verifies (never a partial file under
// its name), the source store byte-identical, and at most the killed run's
// hidden temporaries, which the next run removes.
TEST_F(ShipCli, TwentySigkillTrialsLeaveNoPartialFileAndTheStoreUnchanged) {
  const std::string output = tmp_.Path("killed.gpkg");
  const std::string args = Ship(output, "--corridor " + track_ + " --buffer-m 120 --latest");
  auto spawn = [&](bool overwrite) {
    const pid_t pid = fork();
    if (pid == 0) {
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      const std::string cmd =
          std::string("exec ") + SURVEY_BINARY + " " + args + (overwrite ? " --overwrite" : "");
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    return pid;
  };
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  waitpid(spawn(false), &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "uninterrupted run failed";
  const auto run_us = std::chrono::duration_cast<std::chrono::microseconds>(
                          std::chrono::steady_clock::now() - start)
                          .count();
  const std::string first_manifest = Slurp(store::ShipManifestPath(output));
  const unsigned range_us = static_cast<unsigned>(1.1 * static_cast<double>(run_us)) + 1;
  unsigned seed = 20;
  int complete = 0, absent = 0, left_temporaries = 0, killed = 0;
  for (int trial = 0; trial < 20; ++trial) {
    // Half the trials replace an existing file (--overwrite), half ship anew.
    const bool overwrite = trial % 2 == 0;
    if (!overwrite) {
      std::filesystem::remove(output);
      std::filesystem::remove(store::ShipManifestPath(output));
    }
    seed = seed * 1103515245u + 12345u;
    const int delay_us = static_cast<int>((seed >> 8) % range_us);
    const pid_t pid = spawn(overwrite);
    ASSERT_GT(pid, 0);
    usleep(static_cast<useconds_t>(delay_us));
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    killed += WIFSIGNALED(status);
    EXPECT_EQ(Sha256OfFile(store_), store_sha256_) << "trial " << trial;
    if (std::filesystem::exists(output)) {
      store::ShipManifest manifest;
      std::string error;
      try {
        store::OpenShipFile(output, &manifest);
      } catch (const std::exception& e) {
        error = e.what();
      }
      EXPECT_EQ(error, "") << "trial " << trial << ", " << delay_us << " us";
      ++complete;
    } else {
      ++absent;
    }
    left_temporaries += TemporariesOf(output) + TemporariesOf(store::ShipManifestPath(output)) > 0;
  }
  // The next run removes what the kills left and ships.
  CliResult r = RunSurvey(args + " --overwrite", tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(TemporariesOf(output), 0);
  EXPECT_EQ(TemporariesOf(store::ShipManifestPath(output)), 0);
  EXPECT_EQ(RunSurvey("verify -q " + output, tmp_).exit_code, 0);
  std::printf(
      "ship kill trials (uninterrupted run %lld us): %d killed, %d complete, %d without a target, "
      "%d left hidden temporaries (removed by the next run)\n",
      static_cast<long long>(run_us),
      killed,
      complete,
      absent,
      left_temporaries);
  EXPECT_GE(killed, 10);  // the trials must interrupt, not just watch runs finish
  EXPECT_FALSE(first_manifest.empty());
}

}  // namespace
}  // namespace survey::testing

// The bad-input corpus (issue 15): tests/data/bad/make_cases.py generates
// the cases and their documented exit codes; every verb is run against them
// and must exit with that code, print exactly one `survey: error:` line
// naming the bad file, leave nothing in the output folder, and leave the
// good inputs (a store among them) byte-identical.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli/ingest_cli_support.h"
#include "cli_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

namespace fs = std::filesystem;

struct Case {
  std::string name, args, fragment;
  int exit_code = 0;
};

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
  return s;
}

// Copies the store `from` to `to` and overwrites the header of its
// intersections table's root page: the store opens (its schema is intact) but a b-tree
// page is damaged, as quick_check reports.
void DamageIntersectionsPage(const std::string& from, const std::string& to) {
  fs::copy_file(from, to);
  sqlite3* db = nullptr;
  // Immutable: a plain read-only connection would leave -wal and -shm.
  ASSERT_EQ(sqlite3_open_v2(("file:" + from + "?immutable=1").c_str(),
                            &db,
                            SQLITE_OPEN_READONLY | SQLITE_OPEN_URI,
                            nullptr),
            SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db,
                               "SELECT rootpage, (SELECT page_size FROM pragma_page_size) FROM "
                               "sqlite_master WHERE name = 'intersections'",
                               -1,
                               &stmt,
                               nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  const int64_t page = sqlite3_column_int64(stmt, 0), page_size = sqlite3_column_int64(stmt, 1);
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  std::fstream f(to, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp((page - 1) * page_size);
  const std::string garbage(16, '\x7f');
  f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  ASSERT_TRUE(f.good()) << to;
}

TEST(BadInput, EveryCaseGetsItsExitCodeOneLineAndLeavesNothing) {
  TempDir tmp;
  const std::string corpus = tmp.Path("bad");
  const std::string script = std::string(SURVEY_SOURCE_DIR) + "/tests/data/bad/make_cases.py";
  if (std::system(("/usr/bin/python3 " + script + " " + corpus + " >/dev/null").c_str()) != 0) {
    GTEST_SKIP() << script << " did not run (it needs /usr/bin/python3 with python3-gdal)";
  }
  std::vector<Case> cases;
  {
    std::ifstream in(corpus + "/cases.tsv");
    std::string line;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      Case c;
      std::string code;
      std::getline(ss, c.name, '\t');
      std::getline(ss, c.args, '\t');
      std::getline(ss, code, '\t');
      std::getline(ss, c.fragment, '\t');
      c.exit_code = std::stoi(code);
      cases.push_back(c);
    }
  }
  ASSERT_GE(cases.size(), 210u);

  const std::string image = SynthScene(tmp, "scene", 240, 240);
  const std::string model = TrainSynthModel(tmp, "scene");
  const std::string db = tmp.Path("good.gpkg");
  const std::string pred = tmp.Path("pred.geojson");
  CliResult r = RunSurvey("ingest -q --threads 1 --db " + db + " --survey s --date 2011-06-01 " +
                              "--model " + model + " " + image,
                          tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSurvey("extract -q " + image + " -m " + model + " -o " + pred, tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string damaged = tmp.Path("damaged.gpkg");
  DamageIntersectionsPage(db, damaged);
  const std::string plan = std::string(SURVEY_SOURCE_DIR) + "/samples/suburb/flight_plan.json";
  // A 9-frame recording over the scene, then two copies with a bad first frame.
  {
    std::ofstream small(tmp.Path("small_plan.json"));
    small << R"({"name": "tiny", "seed": 1, "waypoints": [{"lon": -94.55188, "lat": 37.08006},
      {"lon": -94.55053, "lat": 37.08008}], "altitude_agl_m": 100, "speed_mps": 30,
      "max_bank_deg": 45, "initial_position_sigma_m": 15, "initial_heading_sigma_deg": 2,
      "imu": "consumer-mems", "imu_rate_hz": 100, "frame_rate_hz": 2,
      "camera": {"width_px": 64, "height_px": 48, "hfov_deg": 60, "mount": "nadir"}})";
  }
  r = RunSurvey("flight-sim -q --ortho " + image + " --plan " + tmp.Path("small_plan.json") +
                    " -o " + tmp.Path("recording"),
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string truncated_frame = tmp.Path("frame_truncated"),
                    garbage_frame = tmp.Path("frame_garbage");
  for (const std::string& copy : {truncated_frame, garbage_frame}) {
    fs::copy(tmp.Path("recording"), copy, fs::copy_options::recursive);
  }
  {
    const std::string frame = Slurp(truncated_frame + "/frames/000000.png");
    ASSERT_GT(frame.size(), 200u);
    std::ofstream(truncated_frame + "/frames/000000.png", std::ios::binary | std::ios::trunc)
        << frame.substr(0, 100);
    std::ofstream(garbage_frame + "/frames/000000.png", std::ios::binary | std::ios::trunc)
        << "\x89PNG\r\n\x1a\n garbage after the signature";
  }
  const std::vector<std::string> good = {image, model, db, pred, damaged};
  std::vector<std::string> good_bytes;
  for (const auto& f : good) good_bytes.push_back(Slurp(f));
  const std::string out = tmp.Path("out");
  fs::create_directories(out);

  int passed = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name + ": survey " + c.args);
    std::string args = c.args;
    const std::pair<const char*, std::string> slots[] = {
        {"{out}", out},
        {"{image}", image},
        {"{labels}", tmp.Path("scene/year1_labels.tif")},
        {"{model}", model},
        {"{roads}", tmp.Path("scene/year1_roads.geojson")},
        {"{pred}", pred},
        {"{damaged}", damaged},
        {"{plan}", plan},
        {"{truncated_frame}", truncated_frame},
        {"{garbage_frame}", garbage_frame},
        {"{db}", db}};
    for (const auto& [slot, value] : slots) args = Replace(args, slot, value);
    r = RunSurvey(args, tmp);
    const int failures_before =
        ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();
    EXPECT_EQ(r.exit_code, c.exit_code) << r.err;
    ExpectOneErrorLine(r, c.fragment);
    EXPECT_TRUE(fs::is_empty(out))
        << "left in " << out << ": " << fs::directory_iterator(out)->path();
    for (size_t i = 0; i < good.size(); ++i) {
      EXPECT_TRUE(Slurp(good[i]) == good_bytes[i]) << good[i] << " changed";
    }
    for (const std::string& store : {db, damaged}) {
      for (const char* suffix : {"-wal", "-shm", ".lock"}) {
        EXPECT_FALSE(fs::exists(store + suffix)) << store << suffix << " left behind";
      }
    }
    if (::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count() ==
        failures_before) {
      ++passed;
    }
    if (!fs::is_empty(out)) {
      fs::remove_all(out);
      fs::create_directories(out);
    }
  }
  std::printf("bad-input corpus: %d of %zu cases as documented\n", passed, cases.size());
}

}  // namespace
}  // namespace survey::testing

// Helpers for the tests that run `survey ingest` as a process: a generated
// scene through `survey synth`, file snapshots, tiny GeoTIFFs in a given
// CRS, and a child process that can be signalled.
#pragma once

#include <fcntl.h>
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "survey/store/store.h"
#include "survey/util/error.h"

#include "cli_support.h"
#include "test_support.h"

extern char** environ;

namespace survey::testing {

// `survey synth` of one year into tmp/<dir>; returns year1.tif's path.
inline std::string SynthScene(
    const TempDir& tmp, const std::string& dir, double width_m, double height_m, int years = 1) {
  const CliResult r = RunSurvey(
      "synth --out " + tmp.Path(dir) + " --years " + std::to_string(years) + " --width-m " +
          std::to_string(width_m) + " --height-m " + std::to_string(height_m),
      tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return tmp.Path(dir + "/year1.tif");
}

// Trains tmp/<dir>/model.yml on the year-1 truth of a SynthScene (the
// bundled default model finds few intersections in synthetic scenes);
// returns its path.
inline std::string TrainSynthModel(const TempDir& tmp, const std::string& dir) {
  const std::string model = tmp.Path(dir + "/model.yml");
  const CliResult r = RunSurvey("train -i " + tmp.Path(dir + "/year1.tif") + " -l " +
                                    tmp.Path(dir + "/year1_labels.tif") + " -o " + model,
                                tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return model;
}

// A w x h 3-band GeoTIFF at 0.5 m in EPSG `epsg` (a projected CRS in metres),
// top-left corner at (x0, y0).
inline void WriteTinyGeoTiff(
    const std::string& path, int epsg, double x0, double y0, int w = 64, int h = 64) {
  GDALAllRegister();
  GDALDataset* ds = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(
      path.c_str(), w, h, 3, GDT_Byte, nullptr);
  ASSERT_NE(ds, nullptr) << path;
  double gt[6] = {x0, 0.5, 0.0, y0, 0.0, -0.5};
  ds->SetGeoTransform(gt);
  OGRSpatialReference srs;
  srs.importFromEPSG(epsg);
  ds->SetSpatialRef(&srs);
  std::vector<unsigned char> band(static_cast<size_t>(w) * h, 100);
  for (int b = 1; b <= 3; ++b) {
    ASSERT_EQ(
        ds->GetRasterBand(b)->RasterIO(GF_Write, 0, 0, w, h, band.data(), w, h, GDT_Byte, 0, 0),
        CE_None);
  }
  GDALClose(ds);
}

// Splits a command line on spaces (the tests' paths have none).
inline std::vector<std::string> SplitArgs(const std::string& args) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : args) {
    if (c == ' ') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// A store an interrupted ingest left: CheckIntegrity is clean, `survey` is
// still ingesting, and every intersection and road belongs to a tile logged
// done, with the tile's logged counts: whole tiles only. Returns the number
// of done tiles.
inline int ExpectWholeTiles(const std::string& db, const std::string& survey) {
  store::Store st(db, store::OpenMode::kReadOnly);
  const auto problems = st.CheckIntegrity();
  EXPECT_TRUE(problems.empty()) << problems.front();
  const auto s = st.FindSurvey(survey);
  EXPECT_TRUE(s.has_value());
  if (!s) return 0;
  EXPECT_EQ(s->status, store::SurveyStatus::kIngesting);
  std::map<store::TileId, int64_t> n_intersections, n_roads;
  for (const auto& r : st.Intersections(s->id)) ++n_intersections[r.tile_id];
  for (const auto& r : st.Roads(s->id)) ++n_roads[r.tile_id];
  int done = 0;
  for (const auto& e : st.TileLog(s->id)) {
    EXPECT_EQ(e.status, store::TileStatus::kDone) << e.tile_key;
    EXPECT_EQ(n_intersections[e.id], e.n_intersections) << e.tile_key;
    EXPECT_EQ(n_roads[e.id], e.n_roads) << e.tile_key;
    n_intersections.erase(e.id);
    n_roads.erase(e.id);
    ++done;
  }
  EXPECT_TRUE(n_intersections.empty()) << "intersections of tiles not in the log";
  EXPECT_TRUE(n_roads.empty()) << "roads of tiles not in the log";
  return done;
}

// `survey ARGS` as a child process, stdout and stderr to files in `tmp`.
class SurveyChild {
 public:
  SurveyChild(const std::string& args, const TempDir& tmp, const std::string& tag)
      : out_(tmp.Path(tag + "_stdout.txt")), err_(tmp.Path(tag + "_stderr.txt")) {
    std::vector<std::string> argv_s = SplitArgs(args);
    argv_s.insert(argv_s.begin(), SURVEY_BINARY);
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int rc = posix_spawn(&pid_, SURVEY_BINARY, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    EXPECT_EQ(rc, 0) << "posix_spawn " << SURVEY_BINARY;
    if (rc != 0) pid_ = -1;
  }
  ~SurveyChild() {
    if (pid_ > 0 && !waited_) {
      kill(pid_, SIGKILL);
      Wait();
    }
  }
  pid_t pid() const { return pid_; }
  // True while the child has not exited (reaps it when it has).
  bool Running() {
    if (pid_ <= 0 || waited_) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      waited_ = true;
      status_ = status;
      return false;
    }
    return true;
  }
  void Signal(int sig) {
    if (pid_ > 0 && !waited_) kill(pid_, sig);
  }
  int Wait() {
    if (pid_ > 0 && !waited_) {
      waitpid(pid_, &status_, 0);
      waited_ = true;
    }
    return status_;
  }
  std::string err() const { return Slurp(err_); }

 private:
  std::string out_, err_;
  pid_t pid_ = -1;
  bool waited_ = false;
  int status_ = 0;
};

// Done tiles of `survey` in the store at `db` as a reader sees them while a
// writer runs (-1 while the file or the survey does not exist yet or cannot
// be read).
inline int DoneTilesSeen(const std::string& db, const std::string& survey) {
  if (!std::filesystem::exists(db)) return -1;
  try {
    store::Store st(db, store::OpenMode::kReadOnly);
    const auto s = st.FindSurvey(survey);
    return s ? static_cast<int>(st.CompletedTiles(s->id).size()) : -1;
  } catch (const Error&) {
    return -1;
  }
}

// Runs `survey ARGS` as a child (tag `tag` for its output files) and sends
// it `sig` once DoneTilesSeen(db, survey) reaches `tiles`; returns the wait
// status, with the count seen at the signal in *seen and the child's stderr
// in *err. Fails the test if the child ends first (or within 120 s).
inline int SignalAfterTiles(const std::string& args,
                            const TempDir& tmp,
                            const std::string& tag,
                            const std::string& db,
                            const std::string& survey,
                            int tiles,
                            int sig,
                            int* seen,
                            std::string* err) {
  SurveyChild child(args, tmp, tag);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  *seen = -1;
  while (child.Running() && std::chrono::steady_clock::now() < deadline) {
    const int done = DoneTilesSeen(db, survey);
    if (done >= tiles) {
      child.Signal(sig);
      *seen = done;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_GE(*seen, tiles) << "`survey " << args << "` ended before the signal: " << child.err();
  const int status = child.Wait();
  *err = child.err();
  return status;
}

}  // namespace survey::testing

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

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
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

// A test on a SynthScene of width_m x height_m and the model trained on it
// (TrainSynthModel), made in SetUp; image_ and model_ are their paths in tmp_.
class SceneTest : public ::testing::Test {
 protected:
  SceneTest(double width_m, double height_m) : width_m_(width_m), height_m_(height_m) {}
  void SetUp() override {
    image_ = SynthScene(tmp_, "scene", width_m_, height_m_);
    model_ = TrainSynthModel(tmp_, "scene");
  }
  const double width_m_, height_m_;
  TempDir tmp_;
  std::string image_, model_;
};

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

// `survey ARGS` as a child process with its stderr on a pipe, for a verb
// printing "\rVERB: DONE/TOTAL tiles" progress after each committed tile (as
// ingest and merge do without --quiet). WaitForTiles blocks until the child
// reports a number of tiles: an event from the child, so no reader opens the
// store it writes (such a reader races with the writer's locks, issue 15).
class ProgressChild {
 public:
  explicit ProgressChild(const std::string& args) : args_(args) {
    int pipe_fds[2];
    EXPECT_EQ(::pipe(pipe_fds), 0);
    std::vector<std::string> argv_s = SplitArgs(args);
    argv_s.insert(argv_s.begin(), SURVEY_BINARY);
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 2);
    posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
    const int rc = posix_spawn(&pid_, SURVEY_BINARY, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(pipe_fds[1]);
    read_fd_ = pipe_fds[0];
    EXPECT_EQ(rc, 0) << "posix_spawn " << SURVEY_BINARY;
    if (rc != 0) pid_ = -1;
    // The watchdog kills a child that hangs, which ends any read.
    watchdog_ = std::thread([this] {
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
      while (!finished_.load() && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      if (!finished_.load() && pid_ > 0) ::kill(pid_, SIGKILL);
    });
  }
  ~ProgressChild() {
    if (!waited_) {
      Signal(SIGKILL);
      Wait();
    }
  }
  ProgressChild(const ProgressChild&) = delete;
  ProgressChild& operator=(const ProgressChild&) = delete;

  pid_t pid() const { return pid_; }
  // Reads stderr until a progress line `prefix`DONE/ with DONE >= tiles;
  // returns DONE, or -1 if the child closed stderr (ended) first.
  int WaitForTiles(const std::string& prefix, int tiles) {
    char buffer[4096];
    for (;;) {
      for (size_t at; (at = err_.find(prefix, scanned_)) != std::string::npos;) {
        const size_t slash = err_.find('/', at);
        if (slash == std::string::npos) break;  // the rest of the line is still coming
        scanned_ = slash;
        const int done = std::atoi(err_.c_str() + at + prefix.size());
        if (done >= tiles) return done;
      }
      const ssize_t n = ::read(read_fd_, buffer, sizeof(buffer));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return -1;
      err_.append(buffer, static_cast<size_t>(n));
    }
  }
  void Signal(int sig) {
    if (pid_ > 0 && !waited_) ::kill(pid_, sig);
  }
  // Reads the rest of stderr and reaps the child; returns the wait status.
  int Wait() {
    if (waited_) return status_;
    char buffer[4096];
    for (;;) {
      const ssize_t n = ::read(read_fd_, buffer, sizeof(buffer));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      err_.append(buffer, static_cast<size_t>(n));
    }
    ::close(read_fd_);
    if (pid_ > 0) ::waitpid(pid_, &status_, 0);
    waited_ = true;
    finished_.store(true);
    watchdog_.join();
    return status_;
  }
  const std::string& err() const { return err_; }

 private:
  std::string args_, err_;
  pid_t pid_ = -1;
  int read_fd_ = -1;
  size_t scanned_ = 0;
  bool waited_ = false;
  int status_ = 0;
  std::atomic<bool> finished_{false};
  std::thread watchdog_;
};

// Runs `survey ARGS` as a ProgressChild and sends it `sig` as soon as it
// reports `tiles` tiles (progress prefix `prefix`, "ingest: " or "merge: ").
// Returns the wait status, with the count at the signal in *seen and the
// child's whole stderr in *err. Fails the test if the child ends first.
inline int SignalAfterTiles(const std::string& args,
                            const std::string& prefix,
                            int tiles,
                            int sig,
                            int* seen,
                            std::string* err) {
  ProgressChild child(args);
  *seen = child.WaitForTiles(prefix, tiles);
  if (*seen >= 0) child.Signal(sig);
  const int status = child.Wait();
  *err = child.err();
  EXPECT_GE(*seen, tiles) << "`survey " << args << "` ended before the signal: " << *err;
  return status;
}

// The part of a child's stderr from its first error line on (progress lines
// before it are not errors).
inline std::string FromErrorLine(const std::string& err) {
  const size_t at = err.find("survey: error:");
  return at == std::string::npos ? err : err.substr(at);
}

}  // namespace survey::testing

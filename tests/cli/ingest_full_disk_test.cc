// `survey ingest` on a disk that fills up mid-ingest, for real: the store
// lives on a size-limited tmpfs whose free space a ballast file takes. The
// ingest stops with one error line and exit 5 (README, "Errors and exit
// codes"), the store keeps its committed tiles whole and opens in
// `survey info`, and once the ballast is deleted `--resume` finishes it into
// the store an uninterrupted run gives. tests/store/full_disk_test.cc covers
// the library with SQLite's page limit.
//
// Mounting needs root (CI runs as root); elsewhere the test is skipped with
// the reason.
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "cli/ingest_cli_support.h"
#include "cli_support.h"
#include "ingest/ingest_support.h"
#include "test_support.h"

namespace survey {
namespace {

using testing::RunSurvey;
using testing::StoreContent;
using Result = testing::CliResult;

constexpr int64_t kDiskBytes = 8 << 20;
// Free space while the ingest runs: the new store (about 250 kB) and part of
// its WAL; the whole ingest peaks at about 4.7 MB (a 4 MB WAL before its
// checkpoint, then the 0.6 MB store).
constexpr int64_t kFreeBytes = 1536 << 10;

class IngestFullDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    disk_ = tmp_.Path("disk");
    std::filesystem::create_directories(disk_);
    const std::string size = "size=" + std::to_string(kDiskBytes);
    if (::mount("tmpfs", disk_.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, size.c_str()) != 0) {
      GTEST_SKIP() << "cannot mount a " << (kDiskBytes >> 20) << " MB tmpfs at " << disk_
                   << " to fill up (" << std::strerror(errno)
                   << "; needs root, as in CI): tests/store/full_disk_test.cc covers the "
                      "library with SQLite's page limit";
    }
    mounted_ = true;
    image_ = testing::SynthScene(tmp_, "scene", 1000, 800);
    model_ = testing::TrainSynthModel(tmp_, "scene");
  }
  void TearDown() override {
    if (mounted_ && ::umount2(disk_.c_str(), MNT_DETACH) != 0) {
      ADD_FAILURE() << "umount " << disk_ << ": " << std::strerror(errno);
    }
  }
  std::string Args(const std::string& db, bool resume = false) const {
    return "ingest --quiet --threads 1 --tile-size 256 --db " + db +
           " --survey s --date 2011-06-01 --model " + model_ + (resume ? " --resume " : " ") +
           image_;
  }
  // Fills the disk up to kFreeBytes free.
  void WriteBallast(const std::string& path) const {
    std::ofstream out(path, std::ios::binary);
    const std::vector<char> block(64 << 10, 'x');
    for (int64_t n = 0; n < kDiskBytes - kFreeBytes; n += static_cast<int64_t>(block.size())) {
      out.write(block.data(), static_cast<std::streamsize>(block.size()));
    }
    out.close();
    ASSERT_TRUE(out) << "writing the ballast " << path;
    ASSERT_LE(std::filesystem::space(disk_).available, static_cast<uintmax_t>(kFreeBytes));
  }

  testing::TempDir tmp_;
  std::string disk_, image_, model_;
  bool mounted_ = false;
};

TEST_F(IngestFullDisk, StopsWithExit5KeepsWholeTilesAndResumesOnceThereIsSpace) {
  Result r = RunSurvey(Args(tmp_.Path("reference.gpkg")), tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string reference = StoreContent(tmp_.Path("reference.gpkg"), "s");
  ASSERT_GT(reference.size(), 1000u) << reference;

  const std::string ballast = disk_ + "/ballast";
  WriteBallast(ballast);
  const std::string db = disk_ + "/store.gpkg";
  r = RunSurvey(Args(db), tmp_);
  EXPECT_EQ(r.exit_code, 5) << r.err;
  testing::ExpectOneErrorLine(r, "database or disk is full");
  testing::ExpectOneErrorLine(r, "run the same command with --resume");
  std::printf("full disk: %s", r.err.c_str());

  const int done = testing::ExpectWholeTiles(db, "s");
  EXPECT_GT(done, 0) << "the disk filled before the first tile";
  EXPECT_LT(done, 56) << "the disk never filled";
  r = RunSurvey("info --db " + db, tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"status\": \"ingesting\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"tiles_done\": " + std::to_string(done)), std::string::npos) << r.out;

  // Still full: the resume fails the same way and keeps the tiles.
  r = RunSurvey(Args(db, true), tmp_);
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_GE(testing::ExpectWholeTiles(db, "s"), done);

  std::filesystem::remove(ballast);
  r = RunSurvey(Args(db, true), tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(StoreContent(db, "s"), reference);
  store::Store st(db, store::OpenMode::kReadOnly);
  EXPECT_TRUE(st.CheckIntegrity().empty());
  EXPECT_EQ(st.FindSurvey("s")->status, store::SurveyStatus::kComplete);
}

}  // namespace
}  // namespace survey

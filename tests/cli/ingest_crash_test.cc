// Crash safety of `survey ingest` as a process: SIGKILL and SIGINT in the
// middle of an ingest leave a consistent store of whole tiles, and
// `--resume` finishes it into the store an uninterrupted run gives.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <thread>

#include "survey/store/store.h"
#include "survey/util/error.h"

#include "cli/ingest_cli_support.h"
#include "cli_support.h"
#include "ingest/ingest_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

// A 2000x1600 px scene in 256 px tiles: 8 x 7 = 56 tiles, a few seconds on
// one thread, so a signal lands in the middle.
class IngestCrash : public SceneTest {
 protected:
  IngestCrash() : SceneTest(1000, 800) {}
  void SetUp() override {
    SceneTest::SetUp();
    const CliResult r = RunSurvey(Args(tmp_.Path("reference.gpkg")), tmp_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    reference_ = StoreContent(tmp_.Path("reference.gpkg"), "s");
    ASSERT_GT(reference_.size(), 1000u) << reference_;
  }
  std::string Args(const std::string& db, bool resume = false, bool quiet = true) const {
    return std::string("ingest ") + (quiet ? "--quiet " : "") +
           "--threads 1 --tile-size 256 --db " + db + " --survey s --date 2011-06-01 --model " +
           model_ + " " + (resume ? "--resume " : "") + image_;
  }
  // Starts the ingest into `db` and sends `sig` once kSignalAfter tiles are
  // committed (some roads are then written, others wait on later tiles);
  // returns the wait status. Fails if the ingest ended first.
  int InterruptAfterFirstTile(const std::string& db, int sig, int* done_at_signal) {
    return SignalAfterTiles(
        Args(db, false, /*quiet=*/false), "ingest: ", kSignalAfter, sig, done_at_signal, &err_);
  }
  static constexpr int kSignalAfter = 6;
  std::string reference_, err_;
};

TEST_F(IngestCrash, KillNineThenResumeEqualsUninterruptedRun) {
  const std::string db = tmp_.Path("killed.gpkg");
  int seen = 0;
  const int status = InterruptAfterFirstTile(db, SIGKILL, &seen);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "status " << status << err_;
  const int done = ExpectWholeTiles(db, "s");
  std::printf("SIGKILL with %d tiles seen done; store holds %d of 56 whole tiles\n", seen, done);
  EXPECT_GE(done, seen);
  EXPECT_LT(done, 56);
  const CliResult r = RunSurvey(Args(db, true), tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(StoreContent(db, "s"), reference_);
  store::Store st(db, store::OpenMode::kReadOnly);
  EXPECT_TRUE(st.CheckIntegrity().empty());
  EXPECT_EQ(st.FindSurvey("s")->status, store::SurveyStatus::kComplete);
}

TEST_F(IngestCrash, SigintStopsCleanlyWithExit130ThenResumes) {
  const std::string db = tmp_.Path("interrupted.gpkg");
  int seen = 0;
  const int status = InterruptAfterFirstTile(db, SIGINT, &seen);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of stopping: " << status;
  EXPECT_EQ(WEXITSTATUS(status), 130) << err_;
  CliResult r;
  r.err = FromErrorLine(err_);
  ExpectOneErrorLine(r, "interrupted by SIGINT");
  ExpectOneErrorLine(r, "--resume");
  EXPECT_FALSE(std::filesystem::exists(db + "-wal")) << "the store was not closed cleanly";
  const int done = ExpectWholeTiles(db, "s");
  std::printf("SIGINT with %d tiles seen done; store holds %d of 56 whole tiles\n", seen, done);
  EXPECT_GE(done, seen);
  EXPECT_LT(done, 56);
  r = RunSurvey(Args(db, true), tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(StoreContent(db, "s"), reference_);
}

}  // namespace
}  // namespace survey::testing

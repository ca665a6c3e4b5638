// Seeded SIGKILL trials (issue 15): `survey ingest` (2 threads, 56 tiles)
// and `survey merge` (2 shards, 56 tiles) killed at random moments, each
// after a random number of committed tiles plus a random 0-40 ms (so some
// kills land inside a tile's transaction or the merge's final copy). After
// each kill the store passes integrity_check and rtreecheck() with whole
// tiles only, and --resume (ingest) or the rerun (merge) gives the content
// of an uninterrupted run. SURVEY_KILL_TRIALS sets the number of trials per
// verb (default 3, so CI stays short; 20 for the figure).
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <thread>

#include "survey/store/store.h"

#include "cli/ingest_cli_support.h"
#include "cli_support.h"
#include "ingest/ingest_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

namespace fs = std::filesystem;

// Failed assertions so far in the running test.
int Failures() {
  return ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();
}

int Trials() {
  const char* env = std::getenv("SURVEY_KILL_TRIALS");
  return env ? std::max(1, std::atoi(env)) : 3;
}

// 1000x800 px in 128 px tiles with 20 m overlap: 8 x 7 = 56 tiles.
class KillTrials : public SceneTest {
 protected:
  KillTrials() : SceneTest(500, 400) {}
  std::string Ingest(const std::string& db, const std::string& extra = "") const {
    return "ingest --threads 2 --tile-size 128 --overlap-m 20 --db " + db +
           " --survey s --date 2011-06-01 --model " + model_ + " " + extra + image_;
  }
  // Kills `args` (a verb with progress on stderr) after `tiles` committed
  // tiles and `delay_ms`; returns true if the kill landed before it ended.
  static bool KillAfter(const std::string& args,
                        const std::string& prefix,
                        int tiles,
                        int delay_ms) {
    ProgressChild child(args);
    const int seen = child.WaitForTiles(prefix, tiles);
    if (seen >= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
      child.Signal(SIGKILL);
    }
    const int status = child.Wait();
    return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
  }
  static void ExpectSound(const std::string& db) {
    store::Store st(db, store::OpenMode::kReadOnly);
    const auto problems = st.CheckIntegrity();  // integrity_check, foreign keys, rtreecheck()
    EXPECT_TRUE(problems.empty()) << problems.front();
  }
};

TEST_F(KillTrials, IngestKilledAtRandomThenResumedGivesTheUninterruptedStore) {
  const std::string reference_db = tmp_.Path("reference.gpkg");
  const CliResult r = RunSurvey(Ingest(reference_db, "--quiet "), tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string reference = StoreContent(reference_db, "s");
  std::mt19937 random(15);
  int survived = 0, killed = 0, late = 0;
  for (int trial = 0; trial < Trials(); ++trial) {
    SCOPED_TRACE(StrCat("trial ", trial));
    const int failures = Failures();
    const std::string db = tmp_.Path(StrCat("trial", trial, ".gpkg"));
    const int tiles = std::uniform_int_distribution<int>(1, 54)(random);
    const int delay_ms = std::uniform_int_distribution<int>(0, 40)(random);
    if (KillAfter(Ingest(db), "ingest: ", tiles, delay_ms)) {
      ++killed;
      // A kill after the last tile may find the survey complete already.
      const bool complete = store::Store(db, store::OpenMode::kReadOnly).FindSurvey("s")->status ==
                            store::SurveyStatus::kComplete;
      ExpectSound(db);
      late += complete ? 1 : 0;
      if (!complete) {
        ExpectWholeTiles(db, "s");
        const CliResult resumed = RunSurvey(Ingest(db, "--quiet --resume "), tmp_);
        EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
      }
    }
    EXPECT_EQ(StoreContent(db, "s"), reference);
    ExpectSound(db);
    if (Failures() == failures) ++survived;
    fs::remove(db);
  }
  std::printf(
      "ingest kill trials: %d of %d survived (%d killed, %d of them after the survey was "
      "complete)\n",
      survived,
      Trials(),
      killed,
      late);
}

TEST_F(KillTrials, MergeKilledAtRandomLeavesTheOutputAsItWasThenRerunCompletes) {
  std::string shards;
  for (int k = 1; k <= 2; ++k) {
    const std::string shard = tmp_.Path(StrCat("shard", k, ".gpkg"));
    const CliResult r = RunSurvey(Ingest(shard, StrCat("--quiet --shard ", k, "/2 ")), tmp_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    shards += " " + shard;
  }
  // Into a store holding an earlier survey, the harder case (copied into
  // it in one transaction at the end).
  const std::string base = tmp_.Path("base.gpkg");
  CliResult r =
      RunSurvey("ingest --quiet --threads 2 --tile-size 256 --db " + base +
                    " --survey earlier --date 2010-06-01 --model " + model_ + " " + image_,
                tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string reference_db = tmp_.Path("reference.gpkg");
  fs::copy_file(base, reference_db);
  r = RunSurvey("merge --quiet -o " + reference_db + shards, tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string reference = StoreContent(reference_db, "s");
  const std::string base_bytes = Slurp(base);
  std::mt19937 random(15);
  int survived = 0, killed = 0, late = 0;
  for (int trial = 0; trial < Trials(); ++trial) {
    SCOPED_TRACE(StrCat("trial ", trial));
    const int failures = Failures();
    const std::string out = tmp_.Path(StrCat("merged", trial, ".gpkg"));
    fs::copy_file(base, out);
    const int tiles = std::uniform_int_distribution<int>(1, 56)(random);
    const int delay_ms = std::uniform_int_distribution<int>(0, 40)(random);
    bool merged = false;  // a kill after the final commit finds the merge done
    bool killed_late = false;
    if (KillAfter("merge -o " + out + shards, "merge: ", tiles, delay_ms)) {
      ++killed;
      ExpectSound(out);
      const auto s = store::Store(out, store::OpenMode::kReadOnly).FindSurvey("s");
      merged = s.has_value();
      if (merged) {
        ++late;
        killed_late = true;
        EXPECT_EQ(s->status, store::SurveyStatus::kComplete) << "a half-merged survey";
      }
    } else {
      merged = true;
    }
    if (!merged) {
      r = RunSurvey("merge --quiet -o " + out + shards, tmp_);
      EXPECT_EQ(r.exit_code, 0) << r.err;
    }
    EXPECT_EQ(StoreContent(out, "s"), reference);
    ExpectSound(out);
    // A kill between the final commit and the cleanup leaves the staging
    // copy (no destructor runs under SIGKILL); the next merge into that
    // output removes it. Any other path must leave none.
    if (!killed_late) {
      EXPECT_FALSE(fs::exists(out + ".partial"));
    }
    if (Failures() == failures) ++survived;
  }
  EXPECT_EQ(Slurp(base), base_bytes);
  std::printf(
      "merge kill trials: %d of %d survived (%d killed, %d of them after the final commit)\n",
      survived,
      Trials(),
      killed,
      late);
}

}  // namespace
}  // namespace survey::testing

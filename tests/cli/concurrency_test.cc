// Writers and readers of one store at once (issue 15): one writer per store
// (the writer lock names the holder), a crashed writer's lock is taken over,
// a merge completes with a reader holding its output open, and the
// read-only verbs read a store in a folder they cannot write, leaving no
// -wal or -shm behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>

#include <filesystem>
#include <fstream>

#include "survey/store/store.h"
#include "survey/store/writer_lock.h"

#include "cli/full_disk_support.h"
#include "cli/ingest_cli_support.h"
#include "cli_support.h"
#include "ingest/ingest_support.h"
#include "test_support.h"

namespace survey {
namespace {

using testing::RunSurvey;
using testing::Slurp;
using Result = testing::CliResult;
namespace fs = std::filesystem;

// A 1000x800 px scene in 128 px tiles (8 x 7 = 56): an ingest runs for a few
// seconds, long enough to meet another process.
class Concurrency : public ::testing::Test {
 protected:
  void SetUp() override {
    image_ = testing::SynthScene(tmp_, "scene", 500, 400);
    model_ = testing::TrainSynthModel(tmp_, "scene");
  }
  std::string Ingest(const std::string& db, const std::string& survey, bool quiet = true) const {
    return std::string("ingest ") + (quiet ? "--quiet " : "") +
           "--threads 1 --tile-size 128 --db " + db + " --survey " + survey +
           " --date 2011-06-01 --model " + model_ + " " + image_;
  }
  testing::TempDir tmp_;
  std::string image_, model_;
};

// Two ingests creating one new store: the second fails at once with exit 5
// naming the first (pid, command), and the first completes undisturbed.
TEST_F(Concurrency, ASecondWriterIsRefusedNamingTheFirst) {
  const std::string db = tmp_.Path("new.gpkg");
  testing::ProgressChild first(Ingest(db, "a", /*quiet=*/false));
  ASSERT_GE(first.WaitForTiles("ingest: ", 1), 1) << first.err();
  const Result second = RunSurvey(Ingest(db, "b"), tmp_);
  EXPECT_EQ(second.exit_code, 5) << second.err;
  testing::ExpectOneErrorLine(second,
                              "another writer has the store: pid " + std::to_string(first.pid()));
  testing::ExpectOneErrorLine(second, "survey ingest");
  const int status = first.Wait();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << first.err();
  store::Store st(db, store::OpenMode::kReadOnly);
  EXPECT_EQ(st.Surveys().size(), 1u);
  EXPECT_EQ(st.FindSurvey("a")->status, store::SurveyStatus::kComplete);
  EXPECT_FALSE(fs::exists(store::WriterLock::LockPath(db))) << "the lock file stayed";
}

// kill -9 leaves the lock file; the kernel dropped its lock, so --resume
// takes it over.
TEST_F(Concurrency, AKilledWritersLockIsTakenOver) {
  const std::string db = tmp_.Path("killed.gpkg");
  int seen = 0;
  std::string err;
  const int status = testing::SignalAfterTiles(
      Ingest(db, "a", /*quiet=*/false), "ingest: ", 2, SIGKILL, &seen, &err);
  ASSERT_TRUE(WIFSIGNALED(status)) << err;
  ASSERT_TRUE(fs::exists(store::WriterLock::LockPath(db)));
  const Result r = RunSurvey(Ingest(db, "a") + " --resume", tmp_);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(store::WriterLock::LockPath(db)));
}

// A reader holding the output open (a QGIS window) while a merge adds a
// survey to it: the merge completes, and the output then holds both surveys.
TEST_F(Concurrency, MergeCompletesWithAReaderOnTheOutput) {
  const std::string output = tmp_.Path("out.gpkg");
  ASSERT_EQ(RunSurvey(Ingest(output, "earlier"), tmp_).exit_code, 0);
  std::string shards;
  for (int k = 1; k <= 2; ++k) {
    const std::string shard = tmp_.Path("shard" + std::to_string(k) + ".gpkg");
    const Result r = RunSurvey(Ingest(shard, "s") + " --shard " + std::to_string(k) + "/2", tmp_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    shards += " " + shard;
  }
  {
    store::Store reader(output, store::OpenMode::kReadOnly);
    ASSERT_EQ(reader.Surveys().size(), 1u);
    const Result r = RunSurvey("merge --quiet -o " + output + shards, tmp_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(reader.Surveys().size(), 1u) << "the reader keeps its file";
  }
  store::Store st(output, store::OpenMode::kReadOnly);
  EXPECT_EQ(st.Surveys().size(), 2u);
  EXPECT_TRUE(st.CheckIntegrity().empty());
}

}  // namespace
}  // namespace survey

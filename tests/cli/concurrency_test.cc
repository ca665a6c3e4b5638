// Writers and readers of one store at once (issue 15): one writer per store
// (the writer lock names the holder), a crashed writer's lock is taken over,
// a merge completes with a reader holding its output open, and the
// read-only verbs read a store in a folder they cannot write, leaving no
// -wal or -shm behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/mount.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "survey/store/store.h"
#include "survey/store/writer_lock.h"
#include "survey/util/error.h"

#include "cli/full_disk_support.h"
#include "cli/ingest_cli_support.h"
#include "cli_support.h"
#include "ingest/ingest_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

namespace fs = std::filesystem;

// A 1000x800 px scene in 128 px tiles (8 x 7 = 56): an ingest runs for a few
// seconds, long enough to meet another process.
class Concurrency : public SceneTest {
 protected:
  Concurrency() : SceneTest(500, 400) {}
  std::string Ingest(const std::string& db, const std::string& survey, bool quiet = true) const {
    return std::string("ingest ") + (quiet ? "--quiet " : "") +
           "--threads 1 --tile-size 128 --db " + db + " --survey " + survey +
           " --date 2011-06-01 --model " + model_ + " " + image_;
  }
  // The read-only verbs, each reading all of `db`.
  std::vector<std::string> ReadVerbs(const std::string& db) const {
    return {"info --db " + db,
            "query --db " + db + " --bbox -180 -90 180 90 -o " + tmp_.Path("q.geojson"),
            "export-geojson --db " + db + " -o " + tmp_.Path("e.geojson")};
  }
};

// Two ingests creating one new store: the second fails at once with exit 5
// naming the first (pid, command), and the first completes undisturbed.
TEST_F(Concurrency, ASecondWriterIsRefusedNamingTheFirst) {
  const std::string db = tmp_.Path("new.gpkg");
  ProgressChild first(Ingest(db, "a", /*quiet=*/false));
  ASSERT_GE(first.WaitForTiles("ingest: ", 1), 1) << first.err();
  // Stopped while it holds the lock, so on a loaded machine it cannot finish
  // before the second writer tries (the test failed so once under load).
  ASSERT_EQ(kill(first.pid(), SIGSTOP), 0);
  const CliResult second = RunSurvey(Ingest(db, "b"), tmp_);
  ASSERT_EQ(kill(first.pid(), SIGCONT), 0);
  EXPECT_EQ(second.exit_code, 5) << second.err;
  ExpectOneErrorLine(second, "another writer has the store: pid " + std::to_string(first.pid()));
  ExpectOneErrorLine(second, "survey ingest");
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
  const int status =
      SignalAfterTiles(Ingest(db, "a", /*quiet=*/false), "ingest: ", 2, SIGKILL, &seen, &err);
  ASSERT_TRUE(WIFSIGNALED(status)) << err;
  ASSERT_TRUE(fs::exists(store::WriterLock::LockPath(db)));
  const CliResult r = RunSurvey(Ingest(db, "a") + " --resume", tmp_);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(store::WriterLock::LockPath(db)));
}

// A reader holding the output open (a QGIS window) while a merge adds a
// survey to it: the merge completes, and the reader, still open, reads the
// merged store (a rename over the file left it reading the replaced one,
// sharing -wal and -shm by name with the new file's connections).
TEST_F(Concurrency, MergeCompletesWithAReaderOnTheOutput) {
  const std::string output = tmp_.Path("out.gpkg");
  ASSERT_EQ(RunSurvey(Ingest(output, "earlier"), tmp_).exit_code, 0);
  std::string shards;
  for (int k = 1; k <= 2; ++k) {
    const std::string shard = tmp_.Path("shard" + std::to_string(k) + ".gpkg");
    const CliResult r =
        RunSurvey(Ingest(shard, "s") + " --shard " + std::to_string(k) + "/2", tmp_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    shards += " " + shard;
  }
  {
    store::Store reader(output, store::OpenMode::kReadOnly);
    ASSERT_EQ(reader.Surveys().size(), 1u);
    const CliResult r = RunSurvey("merge --quiet -o " + output + shards, tmp_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // The merge wrote into the file the reader has open (one transaction),
    // not a new file renamed over it: the reader sees the merged store.
    EXPECT_EQ(reader.Surveys().size(), 2u);
    EXPECT_TRUE(reader.CheckIntegrity().empty());
  }
  store::Store st(output, store::OpenMode::kReadOnly);
  EXPECT_EQ(st.Surveys().size(), 2u);
  EXPECT_TRUE(st.CheckIntegrity().empty());
}

// The read-only verbs leave no -wal or -shm beside a store (a read-only
// SQLite connection cannot remove them, so every `survey info` left both).
TEST_F(Concurrency, ReadVerbsLeaveNoWalOrShm) {
  const std::string db = tmp_.Path("read.gpkg");
  ASSERT_EQ(RunSurvey(Ingest(db, "a"), tmp_).exit_code, 0);
  const std::string before = Slurp(db);
  for (const std::string& args : ReadVerbs(db)) {
    const CliResult r = RunSurvey(args, tmp_);
    EXPECT_EQ(r.exit_code, 0) << args << ": " << r.err;
    for (const char* suffix : {"-wal", "-shm", ".lock"}) {
      EXPECT_FALSE(fs::exists(db + suffix)) << args << " left " << db << suffix;
    }
    EXPECT_TRUE(Slurp(db) == before) << args << " changed the store";
  }
}

// The read-only verbs while an ingest writes the store: each reads it
// (busy timeout, WAL), none removes the writer's -wal or -shm under it, the
// ingest completes with the content of an undisturbed one, and once both
// are done nothing is left beside the store.
TEST_F(Concurrency, ReadVerbsDuringAWriteLeaveNoWalOrShmAndDoNotDisturbIt) {
  const std::string reference = tmp_.Path("reference.gpkg");
  ASSERT_EQ(RunSurvey(Ingest(reference, "a"), tmp_).exit_code, 0);
  const std::string db = tmp_.Path("written.gpkg");
  ProgressChild writer(Ingest(db, "a", /*quiet=*/false));
  // Three rounds of reads, at 2, 12 and 24 of the 56 tiles committed.
  int reads = 0;
  for (const int tiles : {2, 12, 24}) {
    const int done = writer.WaitForTiles("ingest: ", tiles);
    ASSERT_GE(done, tiles) << writer.err();
    EXPECT_LT(done, 56) << "the ingest ended before the reads";
    for (const std::string& args : ReadVerbs(db)) {
      const CliResult r = RunSurvey(args, tmp_);
      EXPECT_EQ(r.exit_code, 0) << args << ": " << r.err;
      ++reads;
    }
  }
  const int status = writer.Wait();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << writer.err();
  for (const char* suffix : {"-wal", "-shm", ".lock"}) {
    EXPECT_FALSE(fs::exists(db + suffix)) << db << suffix << " left after " << reads << " reads";
  }
  EXPECT_EQ(StoreContent(db, "a"), StoreContent(reference, "a"));
  store::Store st(db, store::OpenMode::kReadOnly);
  EXPECT_TRUE(st.CheckIntegrity().empty());
}

// A store with changes still in its -wal (its writer was killed, or it was
// copied with its -wal) on a read-only file system without a -shm: SQLite
// cannot read it there, so the read verbs exit 3 with one line naming the
// -wal and what to do; the same pair with the -shm beside it is read.
TEST_F(Concurrency, AStoreWithAWalInAFolderTheyCannotWriteIsNamed) {
  const std::string db = tmp_.Path("source.gpkg");
  ASSERT_EQ(RunSurvey(Ingest(db, "a"), tmp_).exit_code, 0);
  TmpfsDisk disk(tmp_.Path("ro"), 16 << 20);
  if (!disk.mounted()) GTEST_SKIP() << disk.reason();
  const std::string ro = disk.dir() + "/source.gpkg", with_shm = disk.dir() + "/shm.gpkg";
  {
    // A write left in the -wal: copied while the writing connection is open
    // (its close would checkpoint and remove the -wal).
    sqlite3* writer = nullptr;
    ASSERT_EQ(sqlite3_open(db.c_str(), &writer), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(writer,
                           "PRAGMA journal_mode=WAL; CREATE TABLE wal_probe(x); "
                           "DROP TABLE wal_probe;",
                           nullptr,
                           nullptr,
                           nullptr),
              SQLITE_OK)
        << sqlite3_errmsg(writer);
    ASSERT_TRUE(fs::exists(db + "-wal"));
    for (const std::string& copy : {ro, with_shm}) {
      fs::copy_file(db, copy);
      fs::copy_file(db + "-wal", copy + "-wal");
    }
    fs::copy_file(db + "-shm", with_shm + "-shm");
    sqlite3_close(writer);
  }
  ASSERT_EQ(::mount(nullptr, disk.dir().c_str(), nullptr, MS_REMOUNT | MS_RDONLY, nullptr), 0)
      << std::strerror(errno);
  for (const std::string& args : ReadVerbs(ro)) {
    const CliResult r = RunSurvey(args, tmp_);
    EXPECT_EQ(r.exit_code, 3) << args << ": " << r.err;
    ExpectOneErrorLine(r, ro + ": holds changes in " + ro + "-wal");
  }
  const CliResult r = RunSurvey("info --db " + with_shm, tmp_);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"a\""), std::string::npos) << r.out;
}

// A store on a read-only file system (a DVD, a read-only share, a folder
// this user cannot write): the read-only verbs read it; WAL mode needed a
// -shm there ("attempt to write a readonly database").
TEST_F(Concurrency, ReadVerbsReadAStoreInAFolderTheyCannotWrite) {
  const std::string db = tmp_.Path("source.gpkg");
  ASSERT_EQ(RunSurvey(Ingest(db, "a"), tmp_).exit_code, 0);
  const CliResult reference = RunSurvey("info --db " + db, tmp_);
  ASSERT_EQ(reference.exit_code, 0) << reference.err;
  TmpfsDisk disk(tmp_.Path("ro"), 16 << 20);
  if (!disk.mounted()) GTEST_SKIP() << disk.reason();
  const std::string ro = disk.dir() + "/source.gpkg";
  fs::copy_file(db, ro);
  ASSERT_EQ(::mount(nullptr, disk.dir().c_str(), nullptr, MS_REMOUNT | MS_RDONLY, nullptr), 0)
      << std::strerror(errno);
  CliResult r = RunSurvey("info --db " + ro, tmp_);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto surveys = [](const std::string& info) {
    return info.substr(info.find("\"surveys\""));
  };
  EXPECT_EQ(surveys(r.out), surveys(reference.out));
  r = RunSurvey("query --db " + ro + " --bbox -180 -90 180 90 -o " + tmp_.Path("q.geojson"), tmp_);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(Slurp(tmp_.Path("q.geojson")).size(), 100u);
  r = RunSurvey("export-geojson --db " + ro + " -o " + tmp_.Path("e.geojson"), tmp_);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = RunSurvey(Ingest(ro, "b"), tmp_);
  EXPECT_EQ(r.exit_code, 5) << "writing is refused: " << r.err;
  ExpectOneErrorLine(r, ro);
}

// --threads 256 over a mosaic of 256 files: each worker's VRT holds its
// inputs through GDAL's dataset pool (100 by default), and the ingest
// failed 60-74 of the 256 tiles on the pool's limit (or stalled);
// SurveySource sizes the pool for the readers.
TEST_F(Concurrency, TwoHundredFiftySixThreadsOverAFolderMosaic) {
  const std::string folder = tmp_.Path("tiles");
  fs::create_directories(folder);
  for (int row = 0; row < 16; ++row) {
    for (int col = 0; col < 16; ++col) {
      WriteTinyGeoTiff(StrCat(folder, "/t_", row, "_", col, ".tif"),
                       32615,
                       362000.0 + 32.0 * col,
                       4105000.0 - 32.0 * row);
    }
  }
  const std::string db = tmp_.Path("vrt.gpkg");
  const CliResult r = RunSurvey("ingest --quiet --threads 256 --tile-size 64 --overlap-m 0 --db " +
                                    db + " --survey s --date 2011-06-01 " + folder,
                                tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  store::Store st(db, store::OpenMode::kReadOnly);
  const auto s = st.FindSurvey("s");
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->status, store::SurveyStatus::kComplete);
  EXPECT_EQ(st.CompletedTiles(s->id).size(), 256u);
}

}  // namespace
}  // namespace survey::testing

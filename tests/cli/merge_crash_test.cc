// All-or-nothing `survey merge` as a process: SIGINT and SIGKILL in the
// middle of a merge leave the output as it was (absent, or byte-identical
// with its earlier surveys), never a partly merged store, and the shards
// untouched; running the same merge again gives the store an uninterrupted
// merge gives.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "survey/store/store.h"
#include "survey/util/error.h"

#include "cli/ingest_cli_support.h"
#include "cli_support.h"
#include "ingest/ingest_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

// A 2000x1600 px scene in 128 px tiles with a narrow overlap: 16 x 13 = 208
// tiles in two shards, so a merge writes for about half a second and a
// signal lands in the middle.
class MergeCrash : public SceneTest {
 protected:
  MergeCrash() : SceneTest(1000, 800) {}
  void SetUp() override {
    SceneTest::SetUp();
    for (int k = 1; k <= 2; ++k) {
      const std::string shard = tmp_.Path("shard" + std::to_string(k) + ".gpkg");
      const CliResult r = RunSurvey(
          IngestArgs(shard, "s") + " --shard " + std::to_string(k) + "/2 " + image_, tmp_);
      ASSERT_EQ(r.exit_code, 0) << r.err;
      shards_ += " " + shard;
    }
    shard_bytes_ = ShardBytes();
  }
  std::string IngestArgs(const std::string& db, const std::string& survey) const {
    return "ingest --quiet --threads 1 --tile-size 128 --overlap-m 20 --db " + db + " --survey " +
           survey + " --date 2011-06-01 --model " + model_;
  }
  std::string MergeArgs(const std::string& output, bool quiet = true) const {
    return std::string("merge ") + (quiet ? "--quiet" : "") + " -o " + output + shards_;
  }
  std::string ShardBytes() const {
    return Slurp(tmp_.Path("shard1.gpkg")) + Slurp(tmp_.Path("shard2.gpkg"));
  }
  // Starts the merge into `output` and sends `sig` once kSignalAfter tiles
  // are in the partial output; returns the wait status.
  int InterruptMerge(const std::string& output, int sig) {
    int seen = -1;
    const int status = SignalAfterTiles(
        MergeArgs(output, /*quiet=*/false), "merge: ", kSignalAfter, sig, &seen, &err_);
    std::printf("signal %d with %d of 208 tiles in the partial output\n", sig, seen);
    return status;
  }
  // The merge run again completes and gives `reference`; no partial output
  // is left.
  void ExpectRerunGives(const std::string& output, const std::string& reference) {
    const CliResult r = RunSurvey(MergeArgs(output), tmp_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(StoreContent(output, "s"), reference);
    EXPECT_FALSE(std::filesystem::exists(output + ".partial"));
    store::Store st(output, store::OpenMode::kReadOnly);
    EXPECT_TRUE(st.CheckIntegrity().empty());
    EXPECT_EQ(st.FindSurvey("s")->status, store::SurveyStatus::kComplete);
  }

  static constexpr int kSignalAfter = 5;
  std::string shards_, shard_bytes_, err_;
};

TEST_F(MergeCrash, SigintLeavesNoOutputAndExits130ThenRerunCompletes) {
  const std::string reference_db = tmp_.Path("reference.gpkg");
  CliResult r = RunSurvey(MergeArgs(reference_db), tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string reference = StoreContent(reference_db, "s");
  ASSERT_GT(reference.size(), 1000u) << reference;

  const std::string output = tmp_.Path("merged.gpkg");
  const int status = InterruptMerge(output, SIGINT);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of stopping: " << status;
  EXPECT_EQ(WEXITSTATUS(status), 130) << err_;
  r.err = FromErrorLine(err_);
  ExpectOneErrorLine(r, "merge interrupted by SIGINT");
  ExpectOneErrorLine(r, "run the same command again");
  for (const char* suffix : {"", "-wal", "-shm", ".partial", ".partial-wal", ".partial-shm"}) {
    EXPECT_FALSE(std::filesystem::exists(output + suffix)) << output << suffix;
  }
  EXPECT_EQ(ShardBytes(), shard_bytes_) << "the merge changed a shard";
  ExpectRerunGives(output, reference);
  EXPECT_EQ(ShardBytes(), shard_bytes_) << "the merge changed a shard";
}

// Into a store that already holds an earlier survey: after kill -9 it is
// byte-identical and still opens; the rerun equals an uninterrupted merge
// into a copy of it (lineage matched to the earlier survey).
TEST_F(MergeCrash, KillNineLeavesTheExistingOutputAsItWasThenRerunCompletes) {
  const std::string output = tmp_.Path("multi.gpkg");
  CliResult r = RunSurvey(IngestArgs(output, "earlier") + " " + image_, tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string copy = tmp_.Path("multi_copy.gpkg");
  std::filesystem::copy_file(output, copy);
  r = RunSurvey(MergeArgs(copy), tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string reference = StoreContent(copy, "s");
  ASSERT_GT(reference.size(), 1000u) << reference;
  ASSERT_NE(reference.find(" P2|"), std::string::npos) << "no lineage matched to 'earlier'";
  const std::string before = Slurp(output);

  const int status = InterruptMerge(output, SIGKILL);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "status " << status << err_;
  EXPECT_EQ(Slurp(output), before) << "the killed merge changed the output";
  EXPECT_FALSE(std::filesystem::exists(output + "-wal"));
  EXPECT_EQ(ShardBytes(), shard_bytes_) << "the merge changed a shard";
  r = RunSurvey("info --db " + output, tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"earlier\""), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("\"s\""), std::string::npos) << "a half-merged survey shows: " << r.out;
  ExpectRerunGives(output, reference);
  EXPECT_EQ(ShardBytes(), shard_bytes_) << "the merge changed a shard";
}

}  // namespace
}  // namespace survey::testing

// Scale-out as the README shows it: two `survey ingest --shard K/2` run
// through GNU parallel, then `survey merge`, equal the single-machine run.
#include <gtest/gtest.h>

#include <cstdlib>

#include "cli/ingest_cli_support.h"
#include "cli_support.h"
#include "ingest/ingest_support.h"
#include "test_support.h"

namespace survey {
namespace {

using testing::RunSurvey;
using testing::StoreContent;
using Result = testing::CliResult;

TEST(IngestParallel, TwoShardsThroughGnuParallelMergeToTheSingleRun) {
  if (std::system("which parallel >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "GNU parallel not installed (`which parallel` failed): apt-get install "
                    "parallel to run this test";
  }
  testing::TempDir tmp;
  const std::string image = testing::SynthScene(tmp, "scene", 600, 500);
  const std::string model = testing::TrainSynthModel(tmp, "scene");
  const std::string common =
      " --quiet --tile-size 256 --survey s --date 2011-06-01 --model " + model + " ";
  Result r = RunSurvey("ingest --db " + tmp.Path("single.gpkg") + common + image, tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const std::string cmd = "parallel --will-cite --halt now,fail=1 " + std::string(SURVEY_BINARY) +
                          " ingest --db " + tmp.Path("shard{}.gpkg") + common +
                          "--threads 1 --shard {}/2 " + image + " ::: 1 2 >" +
                          tmp.Path("parallel.txt") + " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << cmd << "\n"
      << testing::Slurp(tmp.Path("parallel.txt"));
  const std::string shard1 = StoreContent(tmp.Path("shard1.gpkg"), "s");
  const std::string shard2 = StoreContent(tmp.Path("shard2.gpkg"), "s");
  EXPECT_NE(shard1, "no survey");
  EXPECT_NE(shard2, "no survey");

  r = RunSurvey("merge --quiet -o " + tmp.Path("merged.gpkg") + " " + tmp.Path("shard1.gpkg") +
                    " " + tmp.Path("shard2.gpkg"),
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string single = StoreContent(tmp.Path("single.gpkg"), "s");
  EXPECT_GT(single.size(), 500u) << single;
  EXPECT_EQ(StoreContent(tmp.Path("merged.gpkg"), "s"), single);
}

}  // namespace
}  // namespace survey

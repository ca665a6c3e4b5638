// A full disk (simulated by SQLite's page limit) fails the tile being
// written with OutputError and leaves the earlier tiles intact.
#include <gtest/gtest.h>

#include <filesystem>

#include "survey/store/store.h"
#include "survey/util/error.h"

#include "store/store_support.h"
#include "test_support.h"

namespace survey::store {
namespace {

TEST(FullDisk, TileFailsWithOutputErrorAndEarlierTilesSurvive) {
  testing::TempDir tmp;
  const std::string path = tmp.Path("s.gpkg");
  SurveyId survey = 0;
  {
    Store store(path, OpenMode::kCreate);
    survey = store.CreateSurvey(testing::SampleSurvey("a"));
    store.WriteTile(survey, "t0", testing::RandomIntersections(300, 10.0, 50.0, 500.0, 1), {});
  }
  StoreOptions capped;
  capped.max_size_bytes = static_cast<int64_t>(std::filesystem::file_size(path)) + 256 * 1024;
  int written = 1;
  std::string error;
  {
    Store store(path, OpenMode::kReadWrite, capped);
    for (int t = 1; t < 100 && error.empty(); ++t) {
      std::vector<RoadRecord> roads = {testing::SampleRoad({10.0, 50.0}, {10.01, 50.0})};
      try {
        store.WriteTile(survey,
                        "t" + std::to_string(t),
                        testing::RandomIntersections(300, 10.0, 50.0, 500.0, t + 1),
                        roads);
        ++written;
      } catch (const OutputError& e) {
        error = e.what();
      }
    }
    ASSERT_FALSE(error.empty()) << "the cap was never reached";
    EXPECT_NE(error.find("database or disk is full"), std::string::npos) << error;
    // The same connection still reads, and sees whole tiles only.
    EXPECT_EQ(store.CompletedTiles(survey).size(), static_cast<size_t>(written));
    EXPECT_EQ(store.Intersections(survey).size(), static_cast<size_t>(300 * written));
    EXPECT_TRUE(store.CheckIntegrity().empty());
  }
  EXPECT_GT(written, 1);
  Store store(path, OpenMode::kReadWrite);
  EXPECT_TRUE(store.CheckIntegrity().empty());
  EXPECT_EQ(store.Intersections(survey).size(), static_cast<size_t>(300 * written));
  EXPECT_EQ(store.Roads(survey).size(), static_cast<size_t>(written - 1));
  // With room again, the failed tile goes in.
  store.WriteTile(survey, "t" + std::to_string(written), {testing::SampleIntersection(10, 50)}, {});
  EXPECT_EQ(store.CompletedTiles(survey).size(), static_cast<size_t>(written + 1));
}

}  // namespace
}  // namespace survey::store

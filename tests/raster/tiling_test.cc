#include "survey/raster/tiling.h"

#include <gtest/gtest.h>

#include "survey/util/error.h"

namespace survey::raster {
namespace {

struct Case {
  int width, height, tile, overlap;
};

class TilingCases : public ::testing::TestWithParam<Case> {};

TEST_P(TilingCases, CoresPartitionTheRasterAndWindowsAddTheOverlap) {
  const Case c = GetParam();
  const TileGrid grid(c.width, c.height, c.tile, c.overlap);
  EXPECT_EQ(grid.cols(), (c.width + c.tile - 1) / c.tile);
  EXPECT_EQ(grid.rows(), (c.height + c.tile - 1) / c.tile);
  const cv::Rect raster(0, 0, c.width, c.height);
  cv::Mat owners(c.height, c.width, CV_32SC1, cv::Scalar(0));
  for (int i = 0; i < grid.size(); ++i) {
    const Tile t = grid.At(i);
    EXPECT_EQ(t.index, i);
    EXPECT_EQ(t.row * grid.cols() + t.col, i);  // row-major order
    ASSERT_GT(t.core.area(), 0);
    owners(t.core) += 1;
    // The window is the core grown by the overlap, clipped to the raster.
    const cv::Rect grown(t.core.x - c.overlap,
                         t.core.y - c.overlap,
                         t.core.width + 2 * c.overlap,
                         t.core.height + 2 * c.overlap);
    EXPECT_EQ(t.window, grown & raster);
    EXPECT_EQ(t.window & t.core, t.core);
    // Ownership agrees with the cores, at pixel corners and centres.
    EXPECT_EQ(grid.OwnerOf(cv::Point2d(t.core.x, t.core.y)), i);
    EXPECT_EQ(grid.OwnerOf(cv::Point2d(t.core.br().x - 0.5, t.core.br().y - 0.5)), i);
  }
  // Every pixel in exactly one core.
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(owners, &lo, &hi);
  EXPECT_EQ(lo, 1.0);
  EXPECT_EQ(hi, 1.0);
  EXPECT_EQ(grid.OwnerOf(cv::Point2d(-0.01, 0.0)), -1);
  EXPECT_EQ(grid.OwnerOf(cv::Point2d(c.width, 0.0)), -1);
  EXPECT_EQ(grid.OwnerOf(cv::Point2d(0.0, c.height)), -1);
}

INSTANTIATE_TEST_SUITE_P(Sizes,
                         TilingCases,
                         ::testing::Values(Case{1, 1, 1, 0},
                                           Case{1024, 1024, 256, 64},
                                           Case{1025, 1023, 256, 64},
                                           Case{3396, 945, 1024, 160},
                                           Case{300, 50, 512, 13},
                                           Case{17, 33, 5, 40}));

TEST(TileGrid, AlignedWindowsStartOnTheGridAndHoldTheOverlap) {
  const int align = 16;
  const TileGrid grid(3082, 1028, 1000, 133, align);
  for (int i = 0; i < grid.size(); ++i) {
    const Tile t = grid.At(i);
    EXPECT_EQ(t.window.x % align, 0) << i;
    EXPECT_EQ(t.window.y % align, 0) << i;
    // Grown at the top left by less than the alignment, never shrunk.
    const cv::Rect grown(t.core.x - 133, t.core.y - 133, t.core.width + 266, t.core.height + 266);
    const cv::Rect wanted = grown & cv::Rect(0, 0, 3082, 1028);
    EXPECT_EQ(t.window & wanted, wanted) << i;
    EXPECT_LT(wanted.x - t.window.x, align) << i;
    EXPECT_LT(wanted.y - t.window.y, align) << i;
    EXPECT_EQ(t.window.br(), wanted.br()) << i;
  }
  EXPECT_EQ(grid.At(1).window.x, 864);  // 1000 - 133 = 867, down to 864
  EXPECT_THROW(TileGrid(10, 10, 8, 0, 0), OptionError);
}

TEST(TileGrid, RefusesBadOptions) {
  EXPECT_THROW(TileGrid(0, 10, 8, 0), OptionError);
  EXPECT_THROW(TileGrid(10, 10, 0, 0), OptionError);
  EXPECT_THROW(TileGrid(10, 10, 8, -1), OptionError);
  EXPECT_THROW(TileGrid(10, 10, 8, 0).At(4), CheckError);
}

TEST(Shard, ParsesAndPartitionsTheTiles) {
  const Shard s = Shard::Parse("2/3");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 3);
  // 1/99999999999 overflowed sscanf's %d to 1/1215752191 (issue 15).
  for (const char* bad : {"",
                          "3",
                          "0/2",
                          "3/2",
                          "1/0",
                          "a/b",
                          "1/2x",
                          "-1/2",
                          "1/99999999999",
                          "99999999999/99999999999",
                          " 1/2",
                          "1/",
                          "/2"}) {
    EXPECT_THROW(Shard::Parse(bad), OptionError) << bad;
  }
  const TileGrid grid(1000, 700, 128, 32);  // 8 x 6 tiles
  std::vector<int> seen(grid.size(), 0);
  for (int k = 1; k <= 5; ++k) {
    const Shard shard{k, 5};
    const std::vector<int> tiles = shard.Tiles(grid);
    EXPECT_TRUE(std::is_sorted(tiles.begin(), tiles.end()));
    EXPECT_EQ(tiles, shard.Tiles(grid));  // deterministic
    for (int t : tiles) ++seen[t];
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), grid.size());
  EXPECT_EQ(Shard{}.Tiles(grid).size(), static_cast<size_t>(grid.size()));
  EXPECT_EQ(Shard::Parse("2/3").Tiles(grid).front(), 1);
}

}  // namespace
}  // namespace survey::raster

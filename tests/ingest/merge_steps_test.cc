// The named steps of MergeShards (ingest/merge.h): the shards' tile grid
// and a shard tile replayed for the stitcher, on hand-made records.
#include <gtest/gtest.h>

#include "survey/ingest/merge.h"
#include "survey/util/error.h"

#include "store/store_support.h"

namespace survey::ingest {
namespace {

store::TileLogEntry Entry(store::TileId id, const std::string& key) {
  store::TileLogEntry e;
  e.id = id;
  e.tile_key = key;
  return e;
}

// The message of the InputError `f` throws ("" if none).
template <typename F>
std::string InputErrorOf(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MergeSteps, CollectShardTilesPlacesEveryTileOnce) {
  const ShardGrid g = CollectShardTiles(
      {{Entry(1, "r0c0/2x2"), Entry(2, "r1c0/2x2")}, {Entry(1, "r0c1/2x2"), Entry(2, "r1c1/2x2")}},
      {"a.gpkg", "b.gpkg"});
  EXPECT_EQ(g.rows, 2);
  EXPECT_EQ(g.cols, 2);
  ASSERT_EQ(g.tiles.size(), 4u);
  EXPECT_EQ(g.tiles.at(0).shard, 0);
  EXPECT_EQ(g.tiles.at(1).shard, 1);
  EXPECT_EQ(g.tiles.at(2).entry.tile_key, "r1c0/2x2");
  EXPECT_EQ(g.tiles.at(3).entry.id, 2);
}

TEST(MergeSteps, CollectShardTilesRefusesBadShardSets) {
  EXPECT_NE(InputErrorOf([] {
              CollectShardTiles({{Entry(1, "r0c0/1x2")}, {Entry(1, "r0c1/2x2")}}, {"a", "b"});
            }).find("b: tile grid 2x2 differs from 1x2"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([] {
              CollectShardTiles(
                  {{Entry(1, "r0c0/1x2"), Entry(2, "r0c1/1x2")}, {Entry(1, "r0c1/1x2")}},
                  {"a", "b"});
            }).find("b: tile r0c1/1x2 is also in a"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([] {
              CollectShardTiles({{Entry(1, "r0c0/1x2")}}, {"a"});
            }).find("the shards hold 1 of 2 tiles: a shard is missing"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([] { CollectShardTiles({{}}, {"a"}); }).find("a shard is missing"),
            std::string::npos);
}

TEST(MergeSteps, ReplayShardTileStartsFreshLineagesAndLocalEnds) {
  std::vector<store::IntersectionRecord> ints = {testing::SampleIntersection(-94.5, 37.0),
                                                 testing::SampleIntersection(-94.4, 37.0)};
  ints[0].id = 40, ints[1].id = 41;
  for (auto& r : ints) r.lineage_id = 7, r.persistence = 3;
  store::RoadRecord road = testing::SampleRoad({-94.5, 37.0}, {-94.4, 37.0});
  road.id = 9;
  road.lineage_id = 5;
  road.persistence = 2;
  road.ends[0].stored_id = 41;  // the other end dead
  const TileFeatures tf = ReplayShardTile(3, ints, {road}, "a.gpkg", "r0c3/1x4");
  EXPECT_EQ(tf.index, 3);
  ASSERT_EQ(tf.intersections.size(), 2u);
  for (const auto& r : tf.intersections) {
    EXPECT_EQ(r.lineage_id, store::kInvalidLineageId);
    EXPECT_EQ(r.persistence, 1);
  }
  ASSERT_EQ(tf.pieces.size(), 1u);
  EXPECT_EQ(tf.pieces[0].lineage_id, store::kInvalidLineageId);
  EXPECT_EQ(tf.pieces[0].persistence, 1);
  EXPECT_EQ(tf.pieces[0].ends[0].stored_id, store::kInvalidIntersectionId);
  EXPECT_EQ(tf.pieces[0].ends[0].tile_index, 1) << "intersection 41 is the tile's second";
  EXPECT_EQ(tf.pieces[0].ends[1].stored_id, store::kInvalidIntersectionId);
  EXPECT_EQ(tf.pieces[0].ends[1].tile_index, store::IntersectionRef().tile_index);

  road.ends[1].stored_id = 99;  // another tile's
  EXPECT_NE(InputErrorOf([&] {
              ReplayShardTile(3, ints, {road}, "a.gpkg", "r0c3/1x4");
            }).find("a.gpkg: road 9 of tile r0c3/1x4 ends at an intersection of another tile"),
            std::string::npos);
}

}  // namespace
}  // namespace survey::ingest

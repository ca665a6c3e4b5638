// survey merge: the shard stores of one survey (survey ingest --shard K/N)
// combined into one store whose features equal a single-machine ingest.
//
// Each shard store holds one survey with its shard's tiles, road pieces
// unstitched. The merge replays every tile of the grid (the tile keys name
// it) in tiling order through the same SeamStitcher as a single-machine
// ingest and writes them, one transaction per tile, as that ingest would;
// then it matches the survey to the output store's earlier surveys
// (lineage.h) and marks it complete. The output may already hold other
// surveys (earlier years); the survey's name must be new there.
//
// All or nothing: the merge writes OUTPUT.partial (a copy of OUTPUT when it
// exists, Store::CopyTo) and, once the survey is complete, renames it to a
// new OUTPUT (synced), or copies it into an existing OUTPUT in one
// transaction (Store::ReplaceContentWith, so that readers of OUTPUT keep a
// consistent view), so an interrupted, killed or failed merge leaves OUTPUT
// as it was (or absent) and the shards untouched; a rerun replaces the
// leftover OUTPUT.partial. The merge holds OUTPUT's writer lock
// (store/writer_lock.h) throughout, so no other survey writer (ingest, merge,
// diff) changes OUTPUT meanwhile; a reader of OUTPUT (a QGIS window) may stay
// open throughout.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "survey/ingest/ingest.h"
#include "survey/ingest/tile_features.h"

namespace survey::ingest {

struct MergeOptions {
  std::string output;               // store to create or add to
  std::vector<std::string> shards;  // shard stores (read only)
  StitchOptions stitch;
  LineageOptions lineage;
  // Set (e.g. by a SIGINT handler) to stop between tiles: the partial output
  // is removed and MergeShards returns with `interrupted` set, OUTPUT as it
  // was.
  const std::atomic<bool>* stop = nullptr;
  // Called after each tile is committed to the partial output, with the
  // tiles done and the grid's total.
  std::function<void(int done, int total)> progress;
  void Check() const;  // throws OptionError
};

struct MergeSummary {
  store::SurveyId survey = store::kInvalidSurveyId;
  int tiles = 0, tiles_failed = 0;
  int64_t intersections = 0, roads = 0;
  LineageResult lineage;
  bool complete = false;     // false when a shard logged failed tiles
  bool interrupted = false;  // options.stop was set; OUTPUT unchanged
};

// Throws InputError when the shards disagree (survey name, tile grid), a
// shard is incomplete or not a shard store, a tile is missing or appears in
// two shards, or the survey already exists in the output; OutputError when
// another writer has OUTPUT (writer_lock.h);
// store errors as Store documents. OUTPUT is unchanged after any of them.
MergeSummary MergeShards(const MergeOptions& options);

// The steps of MergeShards between opening the shards and writing, each
// testable on its own.

// Where each tile of the grid is: the shard (index into the shard list) and
// its log entry there.
struct ShardTile {
  int shard = -1;
  store::TileLogEntry entry;
};
struct ShardGrid {
  int rows = 0, cols = 0;
  std::map<int, ShardTile> tiles;  // by raster::Tile::index, every tile once
};
// The grid of the shards' tile logs (`tile_logs[s]` read from the shard named
// `paths[s]`). InputError naming the shard when its grid differs from the
// first one's or a tile is also in another shard, and when a tile of the
// grid is in none ("a shard is missing").
ShardGrid CollectShardTiles(const std::vector<std::vector<store::TileLogEntry>>& tile_logs,
                            const std::vector<std::string>& paths);

// A shard's written tile `tile_key` (grid index `index`) as the stitcher
// takes it (tile_features.h): its intersections and road pieces with fresh
// lineages (none, persistence 1; the merged survey is matched afterwards),
// road ends turned from stored intersection ids into indices into the
// tile's intersections. InputError naming `shard_path` and the tile when a
// road ends at another tile's intersection (not a shard store).
TileFeatures ReplayShardTile(int index,
                             std::vector<store::IntersectionRecord> intersections,
                             std::vector<store::RoadRecord> roads,
                             const std::string& shard_path,
                             const std::string& tile_key);

}  // namespace survey::ingest

#include "survey/ingest/merge.h"

#include <fcntl.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <utility>

#include "survey/ingest/tile_features.h"
#include "survey/store/writer_lock.h"
#include "survey/util/error.h"

namespace survey::ingest {
namespace {

// Removes a store file and SQLite's companions (a killed merge's leftover).
void RemoveStoreFiles(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    std::filesystem::remove(path + suffix, ec);
  }
}

// fsync of a file or a directory; throws OutputError naming `what`.
void Sync(const std::string& path, const std::string& what) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  const bool ok = fd >= 0 && ::fsync(fd) == 0;
  if (fd >= 0) ::close(fd);
  if (!ok) throw OutputError(StrCat(what, ": cannot sync ", path, " to disk"));
}

// The partial output, removed when the merge does not get to rename it.
class PartialOutput {
 public:
  explicit PartialOutput(std::string path) : path_(std::move(path)) { RemoveStoreFiles(path_); }
  ~PartialOutput() {
    if (!renamed_) RemoveStoreFiles(path_);
  }
  PartialOutput(const PartialOutput&) = delete;
  PartialOutput& operator=(const PartialOutput&) = delete;
  const std::string& path() const { return path_; }

  // Syncs the closed partial store and renames it to `output` (which does
  // not exist) atomically.
  void RenameTo(const std::string& output) {
    // A -wal with frames holds commits not yet in the file (the partial
    // store), or would be replayed onto the new file (a leftover OUTPUT-wal);
    // either stays only while another process has the store open.
    if (HasWalFrames(path_)) throw OutputError(InUse(path_));
    if (HasWalFrames(output)) throw OutputError(InUse(output));
    Sync(path_, output);
    std::error_code ec;
    std::filesystem::rename(path_, output, ec);
    if (ec) throw OutputError(StrCat(output, ": cannot rename ", path_, " to it: ", ec.message()));
    renamed_ = true;
    const std::string dir = std::filesystem::absolute(output).parent_path().string();
    Sync(dir, output);
  }

  static bool HasWalFrames(const std::string& path) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path + "-wal", ec);
    return !ec && size > 0;
  }
  static std::string InUse(const std::string& path) {
    return StrCat(path,
                  ": open in another process (",
                  path,
                  "-wal holds commits); close it before merging into it");
  }

 private:
  std::string path_;
  bool renamed_ = false;
};

bool Stopped(const MergeOptions& o) { return o.stop && o.stop->load(); }

}  // namespace

void MergeOptions::Check() const {
  if (output.empty()) throw OptionError("merge needs -o OUTPUT");
  if (shards.empty()) throw OptionError("merge needs at least one shard store");
  stitch.Check();
  lineage.Check();
}

ShardGrid CollectShardTiles(const std::vector<std::vector<store::TileLogEntry>>& tile_logs,
                            const std::vector<std::string>& paths) {
  ShardGrid grid;
  int& rows = grid.rows;
  int& cols = grid.cols;
  std::map<int, ShardTile>& tiles = grid.tiles;
  for (size_t s = 0; s < tile_logs.size(); ++s) {
    for (const store::TileLogEntry& e : tile_logs[s]) {
      const ParsedTileKey k = ParseTileKey(e.tile_key);
      if (rows == 0) rows = k.rows, cols = k.cols;
      if (k.rows != rows || k.cols != cols) {
        throw InputError(StrCat(
            paths[s], ": tile grid ", k.rows, "x", k.cols, " differs from ", rows, "x", cols));
      }
      if (tiles.count(k.index())) {
        throw InputError(
            StrCat(paths[s], ": tile ", e.tile_key, " is also in ", paths[tiles[k.index()].shard]));
      }
      tiles[k.index()] = {static_cast<int>(s), e};
    }
  }
  if (rows == 0 || static_cast<int>(tiles.size()) != rows * cols) {
    throw InputError(StrCat(
        "the shards hold ", tiles.size(), " of ", rows * cols, " tiles: a shard is missing"));
  }
  return grid;
}

TileFeatures ReplayShardTile(int index,
                             std::vector<store::IntersectionRecord> intersections,
                             std::vector<store::RoadRecord> roads,
                             const std::string& shard_path,
                             const std::string& tile_key) {
  TileFeatures tf;
  tf.index = index;
  tf.intersections = std::move(intersections);
  // A shard's features started their own lineages; the merged survey
  // starts fresh ones and is matched after the last tile.
  for (auto& r : tf.intersections) r.lineage_id = store::kInvalidLineageId, r.persistence = 1;
  std::map<store::IntersectionId, int> local;
  for (size_t i = 0; i < tf.intersections.size(); ++i) local[tf.intersections[i].id] = i;
  tf.pieces = std::move(roads);
  for (store::RoadRecord& r : tf.pieces) {
    r.lineage_id = store::kInvalidLineageId;
    r.persistence = 1;
    for (store::IntersectionRef& ref : r.ends) {
      if (ref.stored_id == store::kInvalidIntersectionId) continue;
      auto it = local.find(ref.stored_id);
      if (it == local.end()) {
        throw InputError(StrCat(shard_path,
                                ": road ",
                                r.id,
                                " of tile ",
                                tile_key,
                                " ends at an intersection of another tile",
                                " (not a shard store)"));
      }
      ref = store::IntersectionRef();
      ref.tile_index = it->second;
    }
  }
  return tf;
}

MergeSummary MergeShards(const MergeOptions& o) {
  o.Check();
  const store::WriterLock output_lock(o.output);
  std::vector<store::Store> shards;
  std::vector<store::SurveyRecord> surveys;
  for (const std::string& path : o.shards) {
    shards.emplace_back(path, store::OpenMode::kReadOnly);
    const auto list = shards.back().Surveys();
    if (list.size() != 1) {
      throw InputError(StrCat(path, ": a shard store holds one survey, this one ", list.size()));
    }
    if (list[0].status != store::SurveyStatus::kComplete) {
      throw InputError(StrCat(path,
                              ": shard of survey '",
                              list[0].name,
                              "' is not complete (finish it with survey ingest --resume)"));
    }
    if (!surveys.empty() && list[0].name != surveys[0].name) {
      throw InputError(StrCat(path,
                              ": holds survey '",
                              list[0].name,
                              "', ",
                              o.shards[0],
                              " holds '",
                              surveys[0].name,
                              "'"));
    }
    surveys.push_back(list[0]);
  }
  // Every tile of the grid exactly once.
  std::vector<std::vector<store::TileLogEntry>> tile_logs;
  for (size_t s = 0; s < shards.size(); ++s) tile_logs.push_back(shards[s].TileLog(surveys[s].id));
  const ShardGrid grid = CollectShardTiles(tile_logs, o.shards);
  const int rows = grid.rows, cols = grid.cols;
  const std::map<int, ShardTile>& tiles = grid.tiles;
  // Features by tile id, per shard, in id order.
  std::vector<std::map<store::TileId, std::vector<store::IntersectionRecord>>> ints(shards.size());
  std::vector<std::map<store::TileId, std::vector<store::RoadRecord>>> roads(shards.size());
  for (size_t s = 0; s < shards.size(); ++s) {
    for (auto& r : shards[s].Intersections(surveys[s].id)) ints[s][r.tile_id].push_back(r);
    for (auto& r : shards[s].Roads(surveys[s].id)) roads[s][r.tile_id].push_back(r);
  }
  // Tile coverage by tile id, per shard (none in shards of schema < 5).
  std::vector<std::map<store::TileId, store::TileCoverage>> coverage(shards.size());
  for (size_t s = 0; s < shards.size(); ++s) {
    for (auto& c : shards[s].Coverage(surveys[s].id)) coverage[s][c.tile_id] = std::move(c);
  }

  PartialOutput partial(o.output + ".partial");
  const bool output_exists = std::filesystem::exists(o.output);
  if (output_exists) {
    const store::Store existing(o.output, store::OpenMode::kReadWrite);
    if (existing.FindSurvey(surveys[0].name)) {
      throw InputError(StrCat(o.output,
                              ": a survey named '",
                              surveys[0].name,
                              "' already exists; merge into another store"));
    }
    existing.CopyTo(partial.path());
  }
  MergeSummary summary;
  {
    store::Store out(partial.path(), store::OpenMode::kCreate);
    store::SurveyRecord record = surveys[0];
    record.status = store::SurveyStatus::kIngesting;
    summary.survey = out.CreateSurvey(record);
    SeamStitcher stitcher(rows, cols, o.stitch);
    for (const auto& [index, shard_tile] : tiles) {
      if (Stopped(o)) {
        summary.interrupted = true;
        return summary;  // the partial output is removed
      }
      const int s = shard_tile.shard;
      const store::TileLogEntry& e = shard_tile.entry;
      TileFeatures tf;
      tf.index = index;
      if (e.status == store::TileStatus::kDone) {
        // Each tile is replayed once: its records are moved out.
        tf = ReplayShardTile(
            index, std::move(ints[s][e.id]), std::move(roads[s][e.id]), o.shards[s], e.tile_key);
      }
      std::vector<store::RoadRecord> ready = stitcher.Add(tf);
      std::vector<store::IntersectionId> ids;
      if (e.status == store::TileStatus::kDone) {
        const auto cov = coverage[s].find(e.id);
        const auto written = out.WriteTile(summary.survey,
                                           e.tile_key,
                                           tf.intersections,
                                           ready,
                                           cov == coverage[s].end() ? nullptr : &cov->second);
        ids = written.intersection_ids;
        summary.intersections += static_cast<int64_t>(written.intersection_ids.size());
        summary.roads += static_cast<int64_t>(written.road_ids.size());
      } else {
        out.RecordFailedTile(summary.survey, e.tile_key, e.error_message);
        ++summary.tiles_failed;
      }
      stitcher.SetStoredIds(index, ids);
      ++summary.tiles;
      if (o.progress) o.progress(summary.tiles, rows * cols);
    }
    if (summary.tiles_failed == 0) {
      summary.lineage = MatchLineages(out, summary.survey, o.lineage);
      out.FinishSurvey(summary.survey);
      summary.complete = true;
    }
  }
  if (output_exists) {
    // Into the existing file, in one transaction, not by a rename: a reader
    // with OUTPUT open (a QGIS window) keeps a consistent view, and its
    // -wal and -shm, named after the path, never meet a new file.
    store::Store(o.output, store::OpenMode::kReadWrite).ReplaceContentWith(partial.path());
  } else {
    partial.RenameTo(o.output);
  }
  return summary;
}

}  // namespace survey::ingest

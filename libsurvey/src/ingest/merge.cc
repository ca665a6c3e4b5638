#include "survey/ingest/merge.h"

#include <map>

#include "survey/ingest/tile_features.h"
#include "survey/util/error.h"

namespace survey::ingest {
namespace {

struct ShardTile {
  int shard = -1;
  store::TileLogEntry entry;
};

}  // namespace

void MergeOptions::Check() const {
  if (output.empty()) throw OptionError("merge needs -o OUTPUT");
  if (shards.empty()) throw OptionError("merge needs at least one shard store");
  stitch.Check();
  lineage.Check();
}

MergeSummary MergeShards(const MergeOptions& o) {
  o.Check();
  std::vector<store::Store> shards;
  std::vector<store::SurveyRecord> surveys;
  for (const std::string& path : o.shards) {
    shards.emplace_back(path, store::OpenMode::kReadOnly);
    const auto list = shards.back().Surveys();
    if (list.size() != 1) {
      throw InputError(StrCat(path, ": a shard store holds one survey, this one ", list.size()));
    }
    if (list[0].status != store::SurveyStatus::kComplete) {
      throw InputError(StrCat(path, ": shard of survey '", list[0].name,
                              "' is not complete (finish it with survey ingest --resume)"));
    }
    if (!surveys.empty() && list[0].name != surveys[0].name) {
      throw InputError(StrCat(path, ": holds survey '", list[0].name, "', ", o.shards[0],
                              " holds '", surveys[0].name, "'"));
    }
    surveys.push_back(list[0]);
  }
  // Every tile of the grid exactly once.
  int rows = 0, cols = 0;
  std::map<int, ShardTile> tiles;
  for (size_t s = 0; s < shards.size(); ++s) {
    for (const store::TileLogEntry& e : shards[s].TileLog(surveys[s].id)) {
      const ParsedTileKey k = ParseTileKey(e.tile_key);
      if (rows == 0) rows = k.rows, cols = k.cols;
      if (k.rows != rows || k.cols != cols) {
        throw InputError(StrCat(o.shards[s], ": tile grid ", k.rows, "x", k.cols, " differs from ",
                                rows, "x", cols));
      }
      if (tiles.count(k.index())) {
        throw InputError(StrCat(o.shards[s], ": tile ", e.tile_key, " is also in ",
                                o.shards[tiles[k.index()].shard]));
      }
      tiles[k.index()] = {static_cast<int>(s), e};
    }
  }
  if (rows == 0 || static_cast<int>(tiles.size()) != rows * cols) {
    throw InputError(StrCat("the shards hold ", tiles.size(), " of ", rows * cols,
                            " tiles: a shard is missing"));
  }
  // Features by tile id, per shard, in id order.
  std::vector<std::map<store::TileId, std::vector<store::IntersectionRecord>>> ints(shards.size());
  std::vector<std::map<store::TileId, std::vector<store::RoadRecord>>> roads(shards.size());
  for (size_t s = 0; s < shards.size(); ++s) {
    for (auto& r : shards[s].Intersections(surveys[s].id)) ints[s][r.tile_id].push_back(r);
    for (auto& r : shards[s].Roads(surveys[s].id)) roads[s][r.tile_id].push_back(r);
  }

  store::Store out(o.output, store::OpenMode::kCreate);
  MergeSummary summary;
  store::SurveyRecord record = surveys[0];
  record.status = store::SurveyStatus::kIngesting;
  summary.survey = out.CreateSurvey(record);
  SeamStitcher stitcher(rows, cols, o.stitch);
  for (const auto& [index, shard_tile] : tiles) {
    const int s = shard_tile.shard;
    const store::TileLogEntry& e = shard_tile.entry;
    TileFeatures tf;
    tf.index = index;
    if (e.status == store::TileStatus::kDone) {
      tf.intersections = ints[s][e.id];
      // A shard's features started their own lineages; the merged survey
      // starts fresh ones and is matched below.
      for (auto& r : tf.intersections) r.lineage_id = store::kInvalidLineageId, r.persistence = 1;
      std::map<store::IntersectionId, int> local;
      for (size_t i = 0; i < tf.intersections.size(); ++i) local[tf.intersections[i].id] = i;
      tf.pieces = roads[s][e.id];
      for (store::RoadRecord& r : tf.pieces) {
        r.lineage_id = store::kInvalidLineageId;
        r.persistence = 1;
        for (store::IntersectionRef& ref : r.ends) {
          if (ref.stored_id == store::kInvalidIntersectionId) continue;
          auto it = local.find(ref.stored_id);
          if (it == local.end()) {
            throw InputError(StrCat(o.shards[s], ": road ", r.id, " of tile ", e.tile_key,
                                    " ends at an intersection of another tile (not a shard store)"));
          }
          ref = store::IntersectionRef();
          ref.tile_index = it->second;
        }
      }
    }
    std::vector<store::RoadRecord> ready = stitcher.Add(tf);
    std::vector<store::IntersectionId> ids;
    if (e.status == store::TileStatus::kDone) {
      const auto written = out.WriteTile(summary.survey, e.tile_key, tf.intersections, ready);
      ids = written.intersection_ids;
      summary.intersections += static_cast<int64_t>(written.intersection_ids.size());
      summary.roads += static_cast<int64_t>(written.road_ids.size());
    } else {
      out.RecordFailedTile(summary.survey, e.tile_key, e.error_message);
      ++summary.tiles_failed;
    }
    stitcher.SetStoredIds(index, ids);
    ++summary.tiles;
  }
  if (summary.tiles_failed == 0) {
    summary.lineage = MatchLineages(out, summary.survey, o.lineage);
    out.FinishSurvey(summary.survey);
    summary.complete = true;
  }
  return summary;
}

}  // namespace survey::ingest

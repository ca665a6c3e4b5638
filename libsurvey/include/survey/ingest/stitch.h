// Seam merging, second half: road pieces cut at tile core borders
// (tile_features.h) are joined across the borders into continuous roads.
//
// Tiles are added in tiling order (every tile, failed or empty ones too, so
// the stitcher knows when a neighbourhood is complete). A dead end of a new
// piece is joined to a dead end of a piece from an 8-neighbour tile added
// earlier when the ends are within max_gap_m and the roads run on: the
// outward directions of the two ends (over their last direction_span_m) are
// opposite within max_turn_deg. Candidate pairs are taken closest first, each
// end at most once, so the result depends only on the pieces. Joined pieces
// form chains; a chain is written (returned by Add) once every 8-neighbour of
// every tile it touches has been added, with the tile being added then: its
// ends then refer to intersections of that tile (tile_index) or to stored
// ones (stored_id, from SetStoredIds). The joint of two pieces becomes the
// midpoint of their cut points; width is the length-weighted mean, length
// and the (linear) spline are recomputed from the joined polyline.
//
// A single-machine ingest and `survey merge` both feed the same pieces
// through this class in the same order, which is why their stores are equal.
#pragma once

#include <vector>

#include "survey/ingest/tile_features.h"
#include "survey/store/records.h"

namespace survey::ingest {

struct StitchOptions {
  double max_gap_m = 4.0;
  double max_turn_deg = 45.0;
  double direction_span_m = 8.0;
  void Check() const;  // throws OptionError
};

class SeamStitcher {
 public:
  SeamStitcher(int rows, int cols, const StitchOptions& options = {});

  // Adds tile `tile.index`, which must be the next in tiling order. Returns the
  // roads complete with it, to be written in the same transaction as its
  // intersections.
  std::vector<store::RoadRecord> Add(const TileFeatures& tile);
  // The store ids the tile's intersections got (same order); call after
  // writing tile `index` and before adding the next.
  void SetStoredIds(int index, const std::vector<store::IntersectionId>& ids);

  int next_tile() const { return next_tile_; }
  int pending_pieces() const { return pending_; }

 private:
  struct Piece {
    int tile = 0;
    store::RoadRecord record;
    int link[2] = {-1, -1};  // piece joined at end e: (piece << 1) | its end
    bool written = false;
  };
  int LastNeighbour(int tile) const;
  std::vector<store::RoadRecord> TakeReadyChains(int current_tile);
  store::RoadRecord BuildChain(int start_piece, int start_end, std::vector<int>* members);

  int rows_, cols_;
  StitchOptions options_;
  int next_tile_ = 0;
  int pending_ = 0;
  std::vector<Piece> pieces_;
  std::vector<int> open_;                                       // pieces not yet written
  std::vector<std::vector<store::IntersectionId>> stored_ids_;  // per tile
};

}  // namespace survey::ingest

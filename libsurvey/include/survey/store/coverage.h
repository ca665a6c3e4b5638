// Per-tile coverage (schema version 5, table tile_coverage) and the change
// layers written by survey diff (change_intersections, change_roads).
// schema/README.md documents both.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "survey/store/query.h"
#include "survey/store/records.h"

namespace survey::store {

// Which parts of one tile's core had usable pixels, and how much of them the
// classifier called road, on a grid of cells about cell_m on a side. The
// grid is affine in lon/lat (exact to centimetres over a tile): the centre
// of cell (col, row) is origin + col * col_step + row * row_step.
struct TileCoverage {
  TileId tile_id = kInvalidTileId;  // set by the store
  SurveyId survey_id = kInvalidSurveyId;
  int cols = 0, rows = 0;  // >= 1
  double cell_m = 0.0;     // > 0
  LonLat origin;           // centre of cell (0, 0)
  double col_dlon_deg = 0.0, col_dlat_deg = 0.0;
  double row_dlon_deg = 0.0, row_dlat_deg = 0.0;
  LonLatBox box;  // the cells' bounds (set by the store when empty)
  // Row-major, rows * cols each, percent [0, 100]: pixels that are valid
  // (not nodata) and classified (not rejected), and of those the road class.
  std::vector<uint8_t> usable_pct;
  std::vector<uint8_t> road_pct;

  // The cell holding p; false outside the grid.
  bool CellOf(const LonLat& p, int* col, int* row) const;
};

// One row of a change layer.
struct ChangeRow {
  bool road = false;               // change_roads (LINESTRING) or change_intersections (POINT)
  std::vector<LonLat> geometry;    // one point, or >= 2 for a road
  std::string kind;                // unchanged, added, removed, changed, not_observed
  std::string change;              // detail ("branch_count", "extended", ...), may be empty
  int64_t from_id = 0, to_id = 0;  // feature ids in the two surveys, 0 = none
  double distance_m = -1.0;        // < 0: none
  std::string evidence_json = "{}";
};

}  // namespace survey::store

// Internal to store: the column lists of the feature tables and the decoding
// of their rows into records, shared by every reader.
#pragma once

#include "survey/store/records.h"

#include "sqlite.h"

namespace survey::store::internal {

// Columns of `intersections` aliased `i`; geometry first so a query can test
// a row's position before decoding the rest.
extern const char* const kIntersectionColumns;
// Columns of `roads` aliased `r`, with the two road_intersections ends last.
extern const char* const kRoadColumns;

// The same for a ship file's tables (ship_file.h): i.geom, i.fid,
// i.survey_id, i.lineage_id, i.persistence, i.height_mm, i.n_branches,
// i.branches; r.geom, r.fid, r.survey_id, r.lineage_id, r.persistence,
// r.width_cm, r.length_cm, r.spline, r.start_intersection, r.end_intersection.
extern const char* const kShipIntersectionColumns;
extern const char* const kShipRoadColumns;

// Decode the row the cursor is on (columns as above). Throw InputError
// naming the feature for a malformed geometry, JSON array or spline blob.
LonLat ReadIntersectionPosition(const Cursor& row, const Database& db);
void ReadIntersectionRow(const Cursor& row,
                         const Database& db,
                         const LonLat& position,
                         IntersectionRecord* record);
void ReadRoadRow(const Cursor& row, const Database& db, RoadRecord* record);
// Ship file rows (the position is read by ReadIntersectionPosition: the
// geometry is column 0 in both layouts). ECEF is computed from the position.
// The values of a ship file's intersection row: what
// ReadShipIntersectionRow reads, and ShipIntersectionIndex keeps.
struct ShipIntersectionValues {
  int64_t id = 0;
  int64_t survey_id = 0;
  int64_t lineage_id = 0;
  int persistence = 0;
  int64_t height_mm = 0;
  int64_t n_branches = 0;
  const uint8_t* branches = nullptr;  // the blob
  size_t branches_size = 0;
};
ShipIntersectionValues ShipIntersectionValuesOf(const Cursor& row);
// The record of those values (the one decoding of a ship intersection);
// throws InputError naming the feature for a malformed branch blob.
void DecodeShipIntersection(const ShipIntersectionValues& values,
                            const Database& db,
                            const LonLat& position,
                            IntersectionRecord* record);
void ReadShipIntersectionRow(const Cursor& row,
                             const Database& db,
                             const LonLat& position,
                             IntersectionRecord* record);
void ReadShipRoadRow(const Cursor& row, const Database& db, RoadRecord* record);

// surveys.source_files: a JSON array of {"path", "sha256", "size_bytes"}.
std::string SourceFilesJson(const std::vector<SourceFile>& files);

}  // namespace survey::store::internal

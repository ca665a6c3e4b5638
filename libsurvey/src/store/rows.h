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

// Decode the row the cursor is on (columns as above). Throw InputError
// naming the feature for a malformed geometry, JSON array or spline blob.
LonLat ReadIntersectionPosition(const Cursor& row, const Database& db);
void ReadIntersectionRow(const Cursor& row,
                         const Database& db,
                         const LonLat& position,
                         IntersectionRecord* record);
void ReadRoadRow(const Cursor& row, const Database& db, RoadRecord* record);

}  // namespace survey::store::internal

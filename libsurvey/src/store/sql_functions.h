// Internal to store: the SQL functions a GeoPackage's R-tree triggers call
// (GeoPackage 1.3, F.3): ST_IsEmpty, ST_MinX, ST_MaxX, ST_MinY, ST_MaxY of a
// geometry blob. SQLite has none of them, so every connection that may write
// a feature table registers them (deterministic and innocuous: pure
// functions of the blob, fit for triggers). A NULL argument gives NULL; a
// blob that is not a GeoPackage geometry is an SQL error.
#pragma once

#include <sqlite3.h>

namespace survey::store::internal {

// Returns an SQLite result code.
int RegisterGeoPackageFunctions(sqlite3* db);

// A query region's conservative test of an R-tree box, for the SQL function
// survey_box_may_touch(region, minx, maxx, miny, maxy): `region` is bound
// with sqlite3_bind_pointer(..., kBoxFilterPointerType) and outlives the
// statement's run. False only if no point of the box is in the region; the
// query then skips the candidate without reading its row.
class BoxFilter {
 public:
  virtual ~BoxFilter() = default;
  virtual bool MayTouch(double lon_min, double lon_max, double lat_min, double lat_max) const = 0;
};
inline constexpr const char* kBoxFilterPointerType = "survey_box_filter";

// Registers survey_box_may_touch (direct only: not for triggers or views).
// Returns an SQLite result code.
int RegisterQueryFunctions(sqlite3* db);

}  // namespace survey::store::internal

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

}  // namespace survey::store::internal

// Internal to store: the state behind Store, shared by the files that
// implement its parts (store.cc: open and surveys, tiles.cc: writing,
// query.cc: reading, info.cc: summary and checks).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "survey/store/store.h"
#include "survey/store/writer_lock.h"

#include "ship_index.h"
#include "sqlite.h"

namespace survey::store {

// The statements used per feature or per tile, prepared once per connection.
// On a ship file (ship_file.h) the reads use its columns; on a ship file or
// an immutable connection (`writable` false) the writes are placeholders that
// cannot run (the connection is read-only).
struct Statements {
  explicit Statements(internal::Database& db, bool ship_file = false, bool writable = true);

  internal::Statement insert_intersection;
  internal::Statement insert_road;
  internal::Statement insert_road_end;
  internal::Statement insert_tile;
  internal::Statement find_tile;
  internal::Statement delete_tile;
  internal::Statement next_intersection_fid;
  internal::Statement next_road_fid;
  internal::Statement extend_extent;
  internal::Statement survey_status;
  internal::Statement update_intersection_lineage;
  internal::Statement update_road_lineage;
  internal::Statement box_intersections;
  internal::Statement region_intersections;
  internal::Statement box_roads;
  internal::Statement survey_intersections;
  internal::Statement survey_roads;
};

// Decode the row a cursor of Statements' reads is on, in the layout of the
// connection's file (rows.h).
LonLat ReadIntersectionPositionOf(const Store::Impl& impl, const internal::Cursor& row);
void ReadIntersectionOf(const Store::Impl& impl,
                        const internal::Cursor& row,
                        const LonLat& position,
                        IntersectionRecord* record);
void ReadRoadOf(const Store::Impl& impl, const internal::Cursor& row, RoadRecord* record);

struct Store::Impl {
  Impl(const std::string& path, OpenMode mode, const StoreOptions& options);

  // Throws CheckError unless the survey exists; returns its status.
  SurveyStatus RequireSurvey(SurveyId survey);

  // Taken before the file is opened (or created) by a writable open: one
  // writing process per store (writer_lock.h).
  std::unique_ptr<WriterLock> writer_lock;
  internal::Database db;
  int schema_version = 0;
  // A ship file (survey ship, ship_file.h): read-only, its own layout;
  // schema_version is then the version of the store it was made from.
  bool ship_file = false;
  int ship_format_version = 0;
  std::unique_ptr<Statements> statements;  // after the schema is current
  // A ship file opened by OpenShipFile: its intersections in memory
  // (ship_index.h), or null (the R-tree path).
  std::unique_ptr<internal::ShipIntersectionIndex> ship_index;
  // Reused encoding buffers: no allocation per feature.
  std::vector<uint8_t> geometry_buffer;
  std::vector<uint8_t> spline_buffer;
};

}  // namespace survey::store

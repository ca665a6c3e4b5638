#include "rows.h"

#include <GeographicLib/Geocentric.hpp>

#include "survey/util/error.h"
#include "survey/util/json_writer.h"

#include "coding.h"
#include "geometry_blob.h"
#include "ship_blobs.h"
#include "spline_blob.h"

namespace survey::store::internal {

const char* const kIntersectionColumns =
    "i.geom, i.fid, i.survey_id, i.tile_id, i.lineage_id, i.persistence, i.height_m, "
    "i.ecef_x_m, i.ecef_y_m, i.ecef_z_m, i.n_branches, i.branch_azimuths_deg, "
    "i.angle_gaps_deg, i.branch_widths_m";

const char* const kRoadColumns =
    "r.geom, r.fid, r.survey_id, r.tile_id, r.lineage_id, r.persistence, r.width_m, "
    "r.length_m, r.spline, "
    "(SELECT intersection_id FROM road_intersections WHERE road_id = r.fid AND road_end = 0), "
    "(SELECT intersection_id FROM road_intersections WHERE road_id = r.fid AND road_end = 1)";

const char* const kShipIntersectionColumns =
    "i.geom, i.fid, i.survey_id, i.lineage_id, i.persistence, i.height_mm, i.n_branches, "
    "i.branches";

const char* const kShipRoadColumns =
    "r.geom, r.fid, r.survey_id, r.lineage_id, r.persistence, r.width_cm, r.length_cm, r.spline, "
    "r.start_intersection, r.end_intersection";

namespace {

[[noreturn]] void Malformed(const Database& db, const char* layer, int64_t fid, const char* what) {
  throw InputError(StrCat(db.path(), ": ", layer, " ", fid, ": malformed ", what));
}

void ReadNumbers(const Cursor& row,
                 int col,
                 const Database& db,
                 int64_t fid,
                 const char* what,
                 std::vector<double>* values) {
  if (!ParseJsonNumbers(row.TextView(col), values)) Malformed(db, "intersection", fid, what);
}

// A road's nullable spline in column `col`, decoded by `decode` (the store's
// or the ship file's encoding), and its two nullable end intersections in
// the two columns after it.
void ReadSplineAndEnds(const Cursor& row,
                       const Database& db,
                       int col,
                       bool (*decode)(const uint8_t*, size_t, SplineRecord*),
                       RoadRecord* record) {
  record->spline = SplineRecord();
  if (!row.IsNull(col)) {
    size_t size = 0;
    const uint8_t* blob = row.Blob(col, &size);
    if (!decode(blob, size, &record->spline)) Malformed(db, "road", record->id, "spline");
  }
  for (int end = 0; end < 2; ++end) {
    record->ends[end] = IntersectionRef();
    if (!row.IsNull(col + 1 + end)) record->ends[end].stored_id = row.Int(col + 1 + end);
  }
}

}  // namespace

LonLat ReadIntersectionPosition(const Cursor& row, const Database& db) {
  size_t size = 0;
  const uint8_t* blob = row.Blob(0, &size);
  LonLat p;
  if (!ReadPointBlob(blob, size, &p)) Malformed(db, "intersection", row.Int(1), "geometry");
  return p;
}

void ReadIntersectionRow(const Cursor& row,
                         const Database& db,
                         const LonLat& position,
                         IntersectionRecord* record) {
  record->position = position;
  record->id = row.Int(1);
  record->survey_id = row.Int(2);
  record->tile_id = row.Int(3);
  record->lineage_id = row.Int(4);
  record->persistence = static_cast<int>(row.Int(5));
  record->height_m = row.Double(6);
  record->ecef_m = {row.Double(7), row.Double(8), row.Double(9)};
  const int64_t fid = record->id;
  ReadNumbers(row, 11, db, fid, "branch_azimuths_deg", &record->branch_azimuths_deg);
  ReadNumbers(row, 12, db, fid, "angle_gaps_deg", &record->angle_gaps_deg);
  ReadNumbers(row, 13, db, fid, "branch_widths_m", &record->branch_widths_m);
  if (static_cast<int64_t>(record->branch_azimuths_deg.size()) != row.Int(10) ||
      record->angle_gaps_deg.size() != record->branch_azimuths_deg.size() ||
      record->branch_widths_m.size() != record->branch_azimuths_deg.size()) {
    Malformed(db, "intersection", fid, "branches (counts disagree)");
  }
}

void ReadRoadRow(const Cursor& row, const Database& db, RoadRecord* record) {
  record->id = row.Int(1);
  size_t size = 0;
  const uint8_t* blob = row.Blob(0, &size);
  if (!ReadLineStringBlob(blob, size, &record->polyline)) {
    Malformed(db, "road", record->id, "geometry");
  }
  record->survey_id = row.Int(2);
  record->tile_id = row.Int(3);
  record->lineage_id = row.Int(4);
  record->persistence = static_cast<int>(row.Int(5));
  record->width_m = row.Double(6);
  record->length_m = row.Double(7);
  ReadSplineAndEnds(row, db, 8, ReadSplineBlob, record);
}

ShipIntersectionValues ShipIntersectionValuesOf(const Cursor& row) {
  ShipIntersectionValues v;
  v.id = row.Int(1);
  v.survey_id = row.Int(2);
  v.lineage_id = row.Int(3);
  v.persistence = static_cast<int>(row.Int(4));
  v.height_mm = row.Int(5);
  v.n_branches = row.Int(6);
  v.branches = row.Blob(7, &v.branches_size);
  return v;
}

void DecodeShipIntersection(const ShipIntersectionValues& values,
                            const Database& db,
                            const LonLat& position,
                            IntersectionRecord* record) {
  record->position = position;
  record->id = values.id;
  record->survey_id = values.survey_id;
  record->tile_id = kInvalidTileId;
  record->lineage_id = values.lineage_id;
  record->persistence = values.persistence;
  record->height_m = 1e-3 * static_cast<double>(values.height_mm);
  if (!DecodeShipBranches(values.branches, values.branches_size, record) ||
      record->n_branches() != values.n_branches) {
    Malformed(db, "intersection", record->id, "branches");
  }
  const GeographicLib::Geocentric& earth = GeographicLib::Geocentric::WGS84();
  earth.Forward(position.lat_deg,
                position.lon_deg,
                record->height_m,
                record->ecef_m[0],
                record->ecef_m[1],
                record->ecef_m[2]);
}

void ReadShipIntersectionRow(const Cursor& row,
                             const Database& db,
                             const LonLat& position,
                             IntersectionRecord* record) {
  DecodeShipIntersection(ShipIntersectionValuesOf(row), db, position, record);
}

void ReadShipRoadRow(const Cursor& row, const Database& db, RoadRecord* record) {
  record->id = row.Int(1);
  size_t size = 0;
  const uint8_t* blob = row.Blob(0, &size);
  if (!ReadLineStringBlob(blob, size, &record->polyline) || record->polyline.size() < 2) {
    Malformed(db, "road", record->id, "geometry");
  }
  record->survey_id = row.Int(2);
  record->tile_id = kInvalidTileId;
  record->lineage_id = row.Int(3);
  record->persistence = static_cast<int>(row.Int(4));
  record->width_m = 1e-2 * static_cast<double>(row.Int(5));
  record->length_m = 1e-2 * static_cast<double>(row.Int(6));
  ReadSplineAndEnds(row, db, 7, DecodeShipSpline, record);
}

std::string SourceFilesJson(const std::vector<SourceFile>& files) {
  JsonWriter w;
  w.BeginArray();
  for (const SourceFile& f : files) {
    w.BeginObject().Key("path").String(f.path).Key("sha256").String(f.sha256);
    w.Key("size_bytes").Int(f.size_bytes).EndObject();
  }
  w.EndArray();
  return w.str();
}

}  // namespace survey::store::internal

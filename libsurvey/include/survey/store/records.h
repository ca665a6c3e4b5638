// Plain records the feature store reads and writes (schema/README.md documents
// the tables they map to). They hold geodetic data only, with no dependency on
// the extraction modules: the ingest converts its features into these.
//
// Frames and units: lon/lat are EPSG:4326 degrees (longitude first), heights
// are metres above the WGS84 ellipsoid, ECEF is WGS84 Earth-centred
// Earth-fixed metres, azimuths are degrees clockwise from true north in
// [0, 360).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace survey::store {

// Row ids (SQLite rowids, > 0). 0 is the named invalid value of each.
using SurveyId = int64_t;
using IntersectionId = int64_t;
using RoadId = int64_t;
using TileId = int64_t;
// A lineage is one physical feature across surveys; its id is the id of the
// feature that started it (so lineage ids of intersections and of roads are
// separate spaces).
using LineageId = int64_t;
constexpr SurveyId kInvalidSurveyId = 0;
constexpr IntersectionId kInvalidIntersectionId = 0;
constexpr RoadId kInvalidRoadId = 0;
constexpr TileId kInvalidTileId = 0;
constexpr LineageId kInvalidLineageId = 0;

struct LonLat {
  double lon_deg = 0.0;  // [-180, 180]
  double lat_deg = 0.0;  // [-90, 90]
  bool operator==(const LonLat& o) const { return lon_deg == o.lon_deg && lat_deg == o.lat_deg; }
};

struct SourceFile {
  std::string path;    // as given to the ingest
  std::string sha256;  // lowercase hex of the file's contents
  int64_t size_bytes = 0;
  bool operator==(const SourceFile& o) const {
    return path == o.path && sha256 == o.sha256 && size_bytes == o.size_bytes;
  }
};

enum class SurveyStatus { kIngesting, kComplete };

struct SurveyRecord {
  SurveyId id = kInvalidSurveyId;  // assigned by Store::CreateSurvey
  std::string name;                // unique in the store, not empty
  std::string acquisition_date;    // YYYY-MM-DD
  std::string sensor;
  std::vector<SourceFile> source_files;
  double gsd_m = 0.0;                      // ground sampling distance, > 0
  std::string crs_wkt;                     // CRS of the source imagery
  std::string extraction_parameters_json;  // a JSON object ("{}" if none)
  std::string model_hash;                  // e.g. sha256 of the model file
  std::string software_version;
  // Set by the store (UTC, YYYY-MM-DDTHH:MM:SS.SSSZ); ignored on create.
  std::string created_utc;
  std::string completed_utc;  // empty until Store::FinishSurvey
  SurveyStatus status = SurveyStatus::kIngesting;
};

struct IntersectionRecord {
  // Set by the store on write; returned by reads.
  IntersectionId id = kInvalidIntersectionId;
  SurveyId survey_id = kInvalidSurveyId;
  TileId tile_id = kInvalidTileId;
  std::array<double, 3> ecef_m{};  // from (position, height_m)

  LonLat position;
  double height_m = 0.0;  // ellipsoidal
  // kInvalidLineageId on write: the intersection starts its own lineage
  // (lineage id = its id).
  LineageId lineage_id = kInvalidLineageId;
  int persistence = 1;  // surveys this lineage has been seen in so far, >= 1
  // One entry per branch, sorted by azimuth; all three the same length (the
  // branch count). angle_gaps_deg[i] is azimuth i+1 - azimuth i, cyclic.
  std::vector<double> branch_azimuths_deg;
  std::vector<double> angle_gaps_deg;
  std::vector<double> branch_widths_m;

  int n_branches() const { return static_cast<int>(branch_azimuths_deg.size()); }
};

// A clamped B-spline centreline in a local east/north tangent plane (metres)
// whose origin is given geodetically, so the curve keeps its metric shape.
// knots_m.size() == control_en_m.size() + degree + 1. Empty control points
// mean "no spline" (stored as NULL).
struct SplineRecord {
  int degree = 3;  // [1, 255]
  LonLat origin;
  double origin_height_m = 0.0;
  std::vector<double> knots_m;                      // non-decreasing, arc length
  std::vector<std::array<double, 2>> control_en_m;  // (east, north)
};

// One end of a road: an intersection written in the same Store::WriteTile
// call (index into its intersections) or one already stored (by id); neither
// set means a dead end. Reads return stored ids only.
struct IntersectionRef {
  int tile_index = -1;
  IntersectionId stored_id = kInvalidIntersectionId;
  bool empty() const { return tile_index < 0 && stored_id == kInvalidIntersectionId; }
};

struct RoadRecord {
  // Set by the store on write; returned by reads.
  RoadId id = kInvalidRoadId;
  SurveyId survey_id = kInvalidSurveyId;
  TileId tile_id = kInvalidTileId;

  std::vector<LonLat> polyline;  // densified centreline, >= 2 points
  SplineRecord spline;
  double width_m = 0.0;                      // median carriageway width, >= 0
  double length_m = 0.0;                     // along the centreline, >= 0
  LineageId lineage_id = kInvalidLineageId;  // as for intersections
  int persistence = 1;
  std::array<IntersectionRef, 2> ends;  // [0] at polyline.front(), [1] at back()
};

enum class TileStatus { kDone, kFailed };

struct TileLogEntry {
  TileId id = kInvalidTileId;
  std::string tile_key;
  TileStatus status = TileStatus::kDone;
  int64_t n_intersections = 0;
  int64_t n_roads = 0;
  std::string finished_utc;
  std::string error_message;  // kFailed only
};

// A lineage assignment made by matching a survey to the previous ones.
struct LineageUpdate {
  int64_t feature_id = 0;  // IntersectionId or RoadId
  LineageId lineage_id = kInvalidLineageId;
  int persistence = 1;
};

// A survey's alignment to the earlier surveys, estimated when its
// intersections were matched to theirs (ingest/lineage.h; survey_alignments).
struct AlignmentRecord {
  SurveyId survey_id = kInvalidSurveyId;
  // The global offset t, metres east and north in the tangent plane at the
  // survey's centre: earlier position = this survey's position + t.
  double offset_east_m = 0.0;
  double offset_north_m = 0.0;
  int pairs = 0;                    // inlier pairs behind t, >= 0
  int matched = 0;                  // intersections that joined a lineage, >= 0
  int reference_intersections = 0;  // lineage heads considered, >= 0
};

}  // namespace survey::store

// Ship files: the compact, read-only GeoPackage the aircraft's matcher opens
// (written by `survey ship`, export/ship.h; the layout is documented in
// schema/ship/README.md). A ship file holds the intersection descriptors and
// the road splines, widths and connectivity of one selection of a store, in
// compact encodings, with the GeoPackage R-trees; beside it,
// FILE.manifest.json records its SHA-256, size, counts and versions.
//
// Precision of the format (what a record read from a ship file carries):
// positions and road geometry vertices exact (float64 lon/lat); heights to
// 1 mm; branch azimuths to 0.01 deg (angle gaps are recomputed from them, so
// they sum to exactly 360); branch and road widths and road lengths to 1 cm;
// spline knots, control points and origin height as float32 (under 0.1 mm
// within 1 km of the origin); ECEF computed from position and height; no
// tile ids (kInvalidTileId). Road geometry is the store's densified
// centreline simplified (export/ship.h: at most 0.1 m off by default).
//
// The aircraft's open path is OpenShipFile; its contract is below.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "survey/store/store.h"

namespace survey::store {

// The ship file layout this software writes and reads; a file of a newer
// version is refused (IncompatibleError).
constexpr int kShipFormatVersion = 1;
// The manifest's own format (its "format_version").
constexpr int kShipManifestVersion = 1;

// What WriteShipDatabase writes. Ids are kept (the store's fids), so a ship
// file's features have the ids they have in the store.
struct ShipContent {
  int store_schema_version = 0;                   // of the store the content comes from
  std::vector<SurveyRecord> surveys;              // every survey a feature refers to
  std::vector<AlignmentRecord> alignments;        // of those surveys, if recorded
  std::vector<IntersectionRecord> intersections;  // id > 0, unique
  // id > 0, unique; ends by stored_id, each one of `intersections` or none
  // (dead end); >= 2 polyline points.
  std::vector<RoadRecord> roads;
};

struct ShipWriteOptions {
  // SQLite page size of the file: small pages keep the fixed cost of the
  // GeoPackage's ~20 tables and indexes low for small regions.
  int page_size_bytes = 1024;  // a power of two in [512, 65536]
  void Check() const;          // throws OptionError
};

// Writes `content` as a new ship database at `path`, which must not exist
// (or be an empty file, as AtomicFile makes its temporary),
// in one transaction, then VACUUMs it (rollback-journal mode, no free
// pages). Does not sync it. Throws OutputError if `path` exists (other than as an empty file) or
// cannot be written (the partial file is then removed), CheckError for content that breaks the
// contract above or the format's ranges (widths under 655.35 m, |height| under 2000 km, under 65536
// knots).
void WriteShipDatabase(const std::string& path,
                       const ShipContent& content,
                       const ShipWriteOptions& options = {});

// The manifest written beside a ship file (FILE.manifest.json).
struct ShipManifest {
  std::string file_name;  // the ship file's name, without directory
  int64_t size_bytes = 0;
  std::string sha256;  // lowercase hex of the file's bytes
  int ship_format_version = kShipFormatVersion;
  int store_schema_version = 0;
  std::string software_version;
  std::string created_utc;   // YYYY-MM-DDTHH:MM:SS.SSSZ
  std::string source_store;  // path of the store it was made from, as given
  int64_t intersections = 0;
  int64_t roads = 0;
  int64_t road_ends = 0;            // road ends at an intersection
  std::optional<LonLatBox> extent;  // of the features; nullopt if none
  struct Survey {
    SurveyId id = kInvalidSurveyId;
    std::string name;
    std::string acquisition_date;
  };
  std::vector<Survey> surveys;
  // The selection that made it, as a JSON object (region and surveys; see
  // export/ship.h), and size figures; written as given, read back as text.
  std::string selection_json = "{}";
  double road_length_km = 0.0;
  double region_area_km2 = 0.0;
};

// FILE.manifest.json for a ship file FILE.
std::string ShipManifestPath(const std::string& ship_path);
// The manifest as JSON (pretty-printed, with the derived size figures:
// bytes per intersection, per km of road, per km^2 of region).
std::string ShipManifestJson(const ShipManifest& manifest);
// Reads a manifest; throws InputError if it is missing or malformed (names
// the field), IncompatibleError for a newer manifest format.
ShipManifest ReadShipManifest(const std::string& manifest_path);

// The in-memory index of the intersections that OpenShipFile builds once the
// file is verified (the file is immutable while open): its queries then run
// without SQLite's R-tree. Either gives exactly the records of the R-tree
// path (same candidates, same exact test, same decoding).
enum class ShipIndex {
  kNone,         // no index: QueryEllipse and QueryBox use the file's R-tree
  kPositions,    // positions, ids and surveys in memory (32 B an intersection);
                 // the hits' rows read from the file by rowid, one statement a query
  kDescriptors,  // the whole intersection rows in memory (56 B plus the
                 // 2 + 4 x branches B blob an intersection: ~74 B with 4
                 // branches, 74 MB for 1M); queries read nothing from the file
};

struct ShipOpenOptions {
  // The index to build; when it would take more than max_index_memory_bytes
  // the next smaller one that fits is built instead (kDescriptors ->
  // kPositions -> kNone).
  ShipIndex index = ShipIndex::kDescriptors;
  // 512 MiB: kDescriptors up to about 7M intersections, kPositions up to 16M.
  int64_t max_index_memory_bytes = int64_t{512} << 20;
  void Check() const;  // throws OptionError
};

// The index a Store opened by OpenShipFile has (kNone, 0 for any other Store).
struct ShipIndexInfo {
  ShipIndex kind = ShipIndex::kNone;
  int64_t intersections = 0;
  int64_t memory_bytes = 0;  // held by the index
};
ShipIndexInfo ShipIndexOf(const Store& store);

// Verifies a ship file against its manifest and opens it for the matcher.
//
// Contract (the aircraft's open path):
//  - `path` is a ship file with FILE.manifest.json beside it. Nothing may
//    write either while the Store is open (the file is opened immutable:
//    SQLite takes no locks and never looks for a journal).
//  - Checks, in order, and refuses with one line naming the file and the
//    first failure: the manifest reads (InputError) and is not newer
//    (IncompatibleError); its file name matches; the file's size equals the
//    manifest's (a truncated or extended file, InputError); its SHA-256
//    equals the manifest's (any modified byte, InputError); the file opens
//    as a ship file (InputError; a newer ship format: IncompatibleError)
//    whose format and store schema versions equal the manifest's
//    (InputError); PRAGMA quick_check passes (with cell_size_check on,
//    trusted_schema off); the feature counts equal the manifest's.
//    The `survey` tool maps InputError to exit 3, IncompatibleError to 4.
//  - Then builds the intersection index of `options` (ShipIndex), reading
//    every intersection row once; a malformed row (possible only in a file
//    whose manifest was rewritten to match it) fails the open with
//    InputError naming the feature.
//  - Cost: one read of the whole file for the hash (SHA-NI: ~1.5 GB/s), one
//    for quick_check and one of the intersections for the index
//    (BENCHMARKS.md has the figures for 1M intersections).
//  - Returns a read-only Store (OpenMode::kImmutable): QueryEllipse,
//    QueryBox, QueryRoadsBox, Intersections, Roads, IntersectionsById work as
//    on a full store and give the ship file's features with the precision
//    above. The Store is one connection: use it from one thread at a time;
//    open one per thread to query in parallel (each builds its own index).
//    Writes throw OutputError.
//  - `manifest` (optional) gets the verified manifest.
Store OpenShipFile(const std::string& path,
                   ShipManifest* manifest = nullptr,
                   const ShipOpenOptions& options = {});

// The same checks without keeping the Store: returns the verified manifest.
ShipManifest VerifyShipFile(const std::string& path);

}  // namespace survey::store

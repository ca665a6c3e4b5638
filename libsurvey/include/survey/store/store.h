// The feature store: a GeoPackage 1.3 file (SQLite) holding the surveys, the
// intersection and road layers, their connectivity and the per-tile ingest
// log. schema/README.md describes the tables; schema/*.sql is compiled in.
//
// Crash safety: WriteTile is one transaction that also logs the tile, so an
// interrupted ingest leaves whole tiles only and CompletedTiles() tells a
// resumed ingest what is done. Writable stores run in WAL mode, so readers
// (other Store objects, other processes) can query during an ingest.
//
// Thread-safety: a Store is one SQLite connection; use it from one thread at
// a time. Open one Store per thread to read in parallel.
//
// Errors: InputError for a file that is missing (read modes), not SQLite, not
// a GeoPackage, not a survey store, or corrupted; IncompatibleError for a
// schema newer than this software (or older, opened read-only); OutputError
// when a write cannot be done (read-only file, disk full, I/O error, locked);
// OptionError for invalid query regions; CheckError for records that break
// their contract (programmer error in the caller). A failed write leaves the
// store as it was before the call.
#pragma once

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "survey/store/coverage.h"
#include "survey/store/query.h"
#include "survey/store/records.h"

namespace survey::store {

// The read-only modes never migrate: they open the current schema version
// and version 4 (read as it is: no tile coverage, no change layers); older
// versions are refused with IncompatibleError (open once for writing).
enum class OpenMode {
  kReadOnly,  // the file must exist
  // Read-only, and the caller promises that nothing writes the file while it
  // is open and that it was closed cleanly (no -wal file): SQLite then takes
  // no locks (immutable=1), which makes queries faster (BENCHMARKS.md). For
  // shipped stores and read-only media.
  kImmutable,
  // The writable modes take the store's writer lock first (writer_lock.h):
  // while another process writes the store they throw OutputError naming it.
  kReadWrite,  // the file must exist; migrates an older schema
  kCreate,     // creates the store if the file is missing or empty, else as kReadWrite
};

struct StoreOptions {
  // Caps the database file size (SQLite max_page_count); 0 = no cap. A write
  // that would pass it fails with OutputError as on a full disk.
  int64_t max_size_bytes = 0;

  void Check() const;  // throws OptionError
};

struct SurveyCounts {
  SurveyId survey_id = kInvalidSurveyId;
  int64_t intersections = 0;
  // Intersections that continue a lineage of an earlier survey (persistence > 1).
  int64_t intersections_continuing = 0;
  int64_t roads = 0;
  int64_t tiles_done = 0;
  int64_t tiles_failed = 0;
};

struct StoreInfo {
  int schema_version = 0;
  std::vector<SurveyRecord> surveys;  // by id
  std::vector<SurveyCounts> counts;   // one per survey, same order
  int64_t intersections = 0;
  int64_t roads = 0;
  // Union of the feature layers' extents; nullopt while the store is empty.
  std::optional<LonLatBox> extent;
};

struct WriteTileResult {
  TileId tile_id = kInvalidTileId;
  std::vector<IntersectionId> intersection_ids;  // same order as the input
  std::vector<RoadId> road_ids;
};

// The order in which WriteTile assigns ids to a tile's intersections
// (indices into `intersections`; it depends on their positions only): the
// i-th smallest id of a written tile belongs to intersections[order[i]].
std::vector<size_t> IntersectionWriteOrder(const std::vector<IntersectionRecord>& intersections);

struct ShipManifest;
struct ShipOpenOptions;
struct ShipIndexInfo;
class Store;
// ship_file.h: the aircraft's verified open path.
Store OpenShipFile(const std::string& path, ShipManifest* manifest, const ShipOpenOptions& options);
ShipIndexInfo ShipIndexOf(const Store& store);

class Store {
 public:
  Store(const std::string& path, OpenMode mode, const StoreOptions& options = {});
  ~Store();
  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;

  const std::string& path() const;
  bool read_only() const;
  // The store's schema version; for a ship file, the version of the store
  // it was made from.
  int schema_version() const;
  // A ship file (ship_file.h: survey ship's compact read-only GeoPackage)
  // opens read-only with the same reading API; its records carry the
  // format's precision and no tile ids. 0 for a store.
  bool is_ship_file() const;
  int ship_format_version() const;

  // --- Surveys --------------------------------------------------------------
  // Adds a survey in status kIngesting and returns its id. Throws InputError
  // if a survey of that name exists, CheckError for an empty name, a date
  // not of the form YYYY-MM-DD, or a gsd_m that is not > 0.
  SurveyId CreateSurvey(const SurveyRecord& survey);
  std::optional<SurveyRecord> FindSurvey(const std::string& name) const;
  std::vector<SurveyRecord> Surveys() const;  // by id
  // Marks the survey complete (sets completed_utc). Idempotent.
  void FinishSurvey(SurveyId survey);

  // --- Ingest ----------------------------------------------------------------
  // Writes one tile's features and its log entry (status done) in one
  // transaction. Ids, survey_id, tile_id and ECEF of the inputs are ignored
  // and assigned; road ends may refer to this call's intersections by index.
  // Intersection ids are assigned along a Hilbert curve over the tile, not in
  // input order (so rows near on the ground share pages): in the order
  // IntersectionWriteOrder gives. The result gives each input's id.
  // `coverage`, when given, is written with the tile (its tile_id and
  // survey_id are assigned).
  // Throws CheckError for invalid records, a tile already done, or an
  // unknown survey; on any failure nothing of the tile is written.
  WriteTileResult WriteTile(SurveyId survey,
                            const std::string& tile_key,
                            const std::vector<IntersectionRecord>& intersections,
                            const std::vector<RoadRecord>& roads,
                            const TileCoverage* coverage = nullptr);
  // Logs a tile that could not be processed (status failed), replacing an
  // earlier failure of the same tile; a later WriteTile of it replaces this.
  void RecordFailedTile(SurveyId survey, const std::string& tile_key, const std::string& error);
  // Keys of the tiles with status done: what a resumed ingest skips.
  std::set<std::string> CompletedTiles(SurveyId survey) const;
  std::vector<TileLogEntry> TileLog(SurveyId survey) const;  // by id

  // The coverage of the survey's tiles (written by WriteTile; empty for
  // surveys ingested before schema version 5, and for a version-4 store
  // opened read-only), by tile id.
  std::vector<TileCoverage> Coverage(SurveyId survey) const;

  // --- Changes (survey diff) -------------------------------------------------
  // Replaces the change rows of (from_store, from_survey, to_survey) with
  // `rows`, in one transaction. from_store names the store holding the
  // `from` survey ("" = this one). Throws CheckError for a bad row.
  void WriteChanges(const std::string& from_store,
                    const std::string& from_survey,
                    const std::string& to_survey,
                    const std::vector<ChangeRow>& rows);

  // --- Lineage ---------------------------------------------------------------
  // Sets lineage_id and persistence of existing features, all in one
  // transaction. Throws CheckError for an unknown id or persistence < 1.
  void UpdateIntersectionLineages(const std::vector<LineageUpdate>& updates);
  void UpdateRoadLineages(const std::vector<LineageUpdate>& updates);
  // Applies `intersection_updates` (as UpdateIntersectionLineages) and
  // records the survey's alignment, replacing an earlier one, in one
  // transaction: the store never holds a match's lineages without its
  // alignment or the reverse. Throws CheckError for an unknown survey, an
  // invalid update or negative counts; then nothing changes.
  void RecordAlignment(const AlignmentRecord& alignment,
                       const std::vector<LineageUpdate>& intersection_updates = {});
  // The survey's alignment, if one was recorded.
  std::optional<AlignmentRecord> Alignment(SurveyId survey) const;

  // --- Reading ---------------------------------------------------------------
  std::vector<IntersectionRecord> Intersections(SurveyId survey) const;  // by id
  std::vector<RoadRecord> Roads(SurveyId survey) const;                  // by id
  // The intersections of these ids that exist, by id.
  std::vector<IntersectionRecord> IntersectionsById(const std::vector<IntersectionId>& ids) const;
  // Intersections inside the box (edges included), by id.
  std::vector<IntersectionRecord> QueryBox(const LonLatBox& box,
                                           SurveyId survey = kAllSurveys) const;
  // Intersections inside the ellipse (see UncertaintyEllipse), by id: the
  // R-tree gives the candidates in the ellipse's bounding box, each is then
  // tested exactly in double precision.
  std::vector<IntersectionRecord> QueryEllipse(const UncertaintyEllipse& ellipse,
                                               SurveyId survey = kAllSurveys) const;
  // Roads whose polyline touches the box (tested segment by segment in
  // lon/lat), by id.
  std::vector<RoadRecord> QueryRoadsBox(const LonLatBox& box, SurveyId survey = kAllSurveys) const;

  StoreInfo Info() const;
  // Writes a consistent snapshot of the store (committed transactions only)
  // to `path`, which must not exist: SQLite's VACUUM INTO, so the copy is
  // compacted and in rollback-journal mode until it is opened for writing,
  // and not yet synced to disk. Throws OutputError if `path` exists or
  // cannot be written.
  void CopyTo(const std::string& path) const;
  // Replaces this store's whole content with the store at `source_path`
  // (SQLite's online backup of every page) in one write transaction:
  // readers of this store (other processes, a QGIS window) keep their
  // snapshot and see the new content at their next read, and a crash leaves
  // the store as it was (its -wal then holds the uncommitted copy, which the
  // next open discards). Both stores must have the same page size. Throws
  // OutputError when it cannot be written, InputError for a bad source.
  void ReplaceContentWith(const std::string& source_path);
  // PRAGMA integrity_check, foreign_key_check and rtreecheck() of both
  // R-trees; returns the problems found (empty when the store is sound).
  std::vector<std::string> CheckIntegrity() const;

  struct Impl;

 private:
  friend Store OpenShipFile(const std::string& path,
                            ShipManifest* manifest,
                            const ShipOpenOptions& options);
  friend ShipIndexInfo ShipIndexOf(const Store& store);
  std::unique_ptr<Impl> impl_;
};

}  // namespace survey::store

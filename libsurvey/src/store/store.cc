// Opening a store (checks, WAL, migrations) and the surveys table.
#include "survey/store/store.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "survey/store/schema.h"
#include "survey/store/ship_file.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"

#include "rows.h"
#include "sql_functions.h"
#include "store_impl.h"
#include "validate.h"

namespace survey::store {

using internal::Cursor;
using internal::Database;
using internal::Statement;

namespace {

constexpr int64_t kGeoPackageApplicationId = 0x47504B47;

bool Writable(OpenMode mode) { return mode == OpenMode::kReadWrite || mode == OpenMode::kCreate; }

int OpenFlags(OpenMode mode) {
  switch (mode) {
    case OpenMode::kReadOnly:
      return SQLITE_OPEN_READWRITE;  // and query-only: see OpenForReading
    case OpenMode::kImmutable:
      return SQLITE_OPEN_READONLY | SQLITE_OPEN_URI;
    case OpenMode::kReadWrite:
      return SQLITE_OPEN_READWRITE;
    default:
      return SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  }
}

// A missing file gets its own message (SQLite says only "unable to open
// database file", and as an output error for the writable modes).
const std::string& RequireFile(const std::string& path, OpenMode mode) {
  if (mode != OpenMode::kCreate && !std::filesystem::exists(path)) {
    throw InputError(StrCat(path, ": no such store"));
  }
  // SQLite says "disk I/O error" for a folder.
  if (std::filesystem::is_directory(path)) {
    const std::string message = StrCat(path, ": is a folder, not a store file");
    if (Writable(mode)) throw OutputError(message);
    throw InputError(message);
  }
  return path;
}

// The name SQLite opens: the path itself, or for kImmutable a file: URI with
// the characters URIs reserve percent-encoded.
std::string SqliteFilename(const std::string& path, OpenMode mode) {
  if (mode != OpenMode::kImmutable) return path;
  std::string uri = "file:";
  for (const char c : path) {
    if (c == '%' || c == '?' || c == '#') {
      static const char kHex[] = "0123456789ABCDEF";
      uri += '%';
      uri += kHex[(c >> 4) & 0xf];
      uri += kHex[c & 0xf];
    } else {
      uri += c;
    }
  }
  return uri + "?immutable=1";
}

// The writer lock of a writable open (writer_lock.h), after the check that
// the file itself can be written, which names the cause better than a lock
// file that cannot be made beside it.
std::unique_ptr<WriterLock> LockForWriting(const std::string& path) {
  if (std::filesystem::exists(path) && ::access(path.c_str(), W_OK) != 0) {
    throw OutputError(StrCat(path,
                             ": the store is read-only (file permissions or medium); "
                             "cannot open it for writing"));
  }
  return std::make_unique<WriterLock>(path);
}

// kReadOnly opens read-write and sets the connection query-only, so that
// the connection closing last checkpoints a WAL store and removes its -wal
// and -shm (a read-only connection cannot, and left both behind after every
// read). In a folder this process cannot write, SQLite cannot make them:
// then a store closed cleanly (no -wal) opens immutable, which needs
// neither, and one with a -wal read-only through an existing -shm.
// Returns true when the connection ends up immutable.
bool OpenForReading(Database& db, const std::string& path) {
  db.SetQueryOnly();
  // The first read, which opens a WAL store's -wal and -shm.
  const auto first_read = [&db] {
    return sqlite3_exec(db.get(), "PRAGMA schema_version", nullptr, nullptr, nullptr);
  };
  int rc = first_read();
  const auto cannot_make_files = [](int code) {
    const int primary = code & 0xff;
    return primary == SQLITE_CANTOPEN || primary == SQLITE_READONLY || primary == SQLITE_IOERR;
  };
  if (!cannot_make_files(rc)) {
    db.Check(rc, "reading the store");
    return false;
  }
  if (std::filesystem::exists(path + "-wal")) {
    db.Reopen(path, SQLITE_OPEN_READONLY);
    rc = first_read();
    if (!cannot_make_files(rc)) {
      db.Check(rc, "reading the store");
      return false;
    }
    throw InputError(StrCat(path,
                            ": holds changes in ",
                            path,
                            "-wal that need its folder to be writable to be read (",
                            sqlite3_errmsg(db.get()),
                            "); open it once with write access, or copy the store and its -wal"));
  }
  db.Reopen(SqliteFilename(path, OpenMode::kImmutable), OpenFlags(OpenMode::kImmutable));
  return true;
}

int64_t PragmaInt(Database& db, const std::string& pragma) {
  Statement s(db, "PRAGMA " + pragma);
  Cursor c(s);
  return c.Step() ? c.Int(0) : 0;
}

bool HasTable(Database& db, const std::string& name) {
  Statement s(db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?1");
  Cursor c(s);
  c.Bind(1, name);
  return c.Step();
}

// The store's schema version: 0 for an empty database. Throws InputError for
// a database that is not a survey store.
int ReadSchemaVersion(Database& db) {
  // The first read of the file: SQLite notices here a file that is not a
  // database (SQLITE_NOTADB -> InputError). An empty database may already
  // have a header page (switching to WAL writes one).
  const int64_t application_id = PragmaInt(db, "application_id");
  if (application_id == 0 && PragmaInt(db, "schema_version") == 0) return 0;
  if (application_id != kGeoPackageApplicationId) {
    throw InputError(StrCat(db.path(),
                            ": not a GeoPackage (SQLite application_id ",
                            application_id,
                            ", expected 0x47504B47)"));
  }
  if (!HasTable(db, "survey_schema")) {
    throw InputError(StrCat(db.path(), ": a GeoPackage but not a survey store (no survey_schema)"));
  }
  Statement s(db, "SELECT version FROM survey_schema");
  Cursor c(s);
  if (!c.Step()) throw InputError(StrCat(db.path(), ": survey_schema has no version row"));
  return static_cast<int>(c.Int(0));
}

// Applies the migrations after the stored version in one IMMEDIATE
// transaction, re-reading the version inside it so two processes opening the
// same old store migrate it once.
int Migrate(Database& db) {
  internal::Transaction transaction(db);
  const int from = ReadSchemaVersion(db);
  for (const Migration& m : Migrations()) {
    if (m.version <= from) continue;
    db.Exec(m.sql, StrCat("applying schema ", m.name));
    // Prepared after 0001 has created the table.
    Statement set_version(db, "UPDATE survey_schema SET version = ?1");
    Cursor(set_version).Bind(1, static_cast<int64_t>(m.version)).Run();
  }
  transaction.Commit();
  return CurrentSchemaVersion();
}

// A ship file (ship_file.h) is a GeoPackage with a ship_schema table; its
// versions (ship format, source store schema), or nullopt for other files.
std::optional<std::pair<int, int>> ShipVersions(Database& db) {
  if (PragmaInt(db, "application_id") != kGeoPackageApplicationId) return std::nullopt;
  if (!HasTable(db, "ship_schema")) return std::nullopt;
  Statement s(db, "SELECT version, store_schema_version FROM ship_schema");
  Cursor c(s);
  if (!c.Step()) throw InputError(StrCat(db.path(), ": ship_schema has no version row"));
  return std::make_pair(static_cast<int>(c.Int(0)), static_cast<int>(c.Int(1)));
}

constexpr int kOldestReadOnlySchemaVersion = 4;

void CheckVersion(const Database& db, int version, OpenMode mode) {
  const int current = CurrentSchemaVersion();
  if (version > current) {
    throw IncompatibleError(StrCat(db.path(),
                                   ": store schema version ",
                                   version,
                                   " is newer than this survey software supports (",
                                   current,
                                   "); use a newer survey"));
  }
  // A read-only open does not migrate. Version 4 lacks only what version 5
  // added (tile_coverage, the change layers): it reads as it is, with
  // Coverage() empty (callers check schema_version()).
  if (version < current && !Writable(mode) && version < kOldestReadOnlySchemaVersion) {
    throw IncompatibleError(StrCat(db.path(),
                                   ": store schema version ",
                                   version,
                                   " is older than ",
                                   kOldestReadOnlySchemaVersion,
                                   ", the oldest read without migrating; open it once for "
                                   "writing to migrate it to ",
                                   current));
  }
}

SurveyRecord ReadSurveyRow(const Cursor& c, Database& db) {
  SurveyRecord s;
  s.id = c.Int(0);
  s.name = c.Text(1);
  s.acquisition_date = c.Text(2);
  s.sensor = c.Text(3);
  s.gsd_m = c.Double(5);
  s.crs_wkt = c.Text(6);
  s.extraction_parameters_json = c.Text(7);
  s.model_hash = c.Text(8);
  s.software_version = c.Text(9);
  s.created_utc = c.Text(10);
  s.completed_utc = c.Text(11);
  s.status = c.Text(12) == "complete" ? SurveyStatus::kComplete : SurveyStatus::kIngesting;
  // SQLite's own JSON functions read the file list back.
  Statement files(db,
                  "SELECT json_extract(value, '$.path'), json_extract(value, '$.sha256'), "
                  "json_extract(value, '$.size_bytes') FROM json_each(?1)");
  Cursor f(files);
  f.Bind(1, c.Text(4));
  while (f.Step()) s.source_files.push_back({f.Text(0), f.Text(1), f.Int(2)});
  return s;
}

const char* const kSurveyColumns =
    "id, name, acquisition_date, sensor, source_files, gsd_m, crs_wkt, extraction_parameters, "
    "model_hash, software_version, created_utc, completed_utc, status";

}  // namespace

namespace {

// A ship file has no ingest tables, and an immutable connection does not
// trust the schema's triggers, so the write statements cannot be prepared
// there: on such connections (never writable) they are placeholders that
// fail with OutputError if ever run.
std::string WriteSql(bool writable, const std::string& sql) {
  // Takes any binding a write statement gets (at most 14).
  return writable ? sql
                  : "SELECT survey_read_only(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, "
                    "?13, ?14)";
}

// The placeholders' function: fails as a write to a read-only file does
// (SQLITE_READONLY, so Database::Check throws OutputError).
void ReadOnlyFunction(sqlite3_context* context, int, sqlite3_value**) {
  sqlite3_result_error(
      context, "opened read-only (immutable, or a ship file): it takes no writes", -1);
  sqlite3_result_error_code(context, SQLITE_READONLY);
}

int RegisterReadOnlyFunction(sqlite3* db) {
  return sqlite3_create_function_v2(db,
                                    "survey_read_only",
                                    -1,
                                    SQLITE_UTF8 | SQLITE_DIRECTONLY,
                                    nullptr,
                                    ReadOnlyFunction,
                                    nullptr,
                                    nullptr,
                                    nullptr);
}

const char* IntersectionColumns(bool ship_file) {
  return ship_file ? internal::kShipIntersectionColumns : internal::kIntersectionColumns;
}

const char* RoadColumns(bool ship_file) {
  return ship_file ? internal::kShipRoadColumns : internal::kRoadColumns;
}

}  // namespace

Statements::Statements(Database& db, bool ship_file, bool writable)
    : insert_intersection(
          db,
          WriteSql(writable,
                   "INSERT INTO intersections (fid, geom, survey_id, tile_id, lineage_id, "
                   "persistence, height_m, ecef_x_m, ecef_y_m, ecef_z_m, n_branches, "
                   "branch_azimuths_deg, angle_gaps_deg, branch_widths_m) "
                   "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)")),
      insert_road(
          db,
          WriteSql(writable,
                   "INSERT INTO roads (fid, geom, survey_id, tile_id, lineage_id, persistence, "
                   "width_m, length_m, spline) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)")),
      insert_road_end(
          db,
          WriteSql(writable,
                   "INSERT INTO road_intersections (road_id, road_end, intersection_id) "
                   "VALUES (?1, ?2, ?3)")),
      insert_tile(
          db,
          WriteSql(writable,
                   "INSERT INTO ingest_tiles (survey_id, tile_key, status, n_intersections, "
                   "n_roads, error_message) VALUES (?1, ?2, ?3, ?4, ?5, ?6)")),
      find_tile(
          db,
          WriteSql(writable,
                   "SELECT id, status FROM ingest_tiles WHERE survey_id = ?1 AND tile_key = ?2")),
      delete_tile(db, WriteSql(writable, "DELETE FROM ingest_tiles WHERE id = ?1")),
      // The largest fid ever used (AUTOINCREMENT's sqlite_sequence), so an
      // explicit fid, and the lineage id taken from it, is never reused.
      next_intersection_fid(
          db,
          WriteSql(writable,
                   "SELECT 1 + MAX(COALESCE((SELECT seq FROM sqlite_sequence WHERE "
                   "name = 'intersections'), 0), COALESCE((SELECT MAX(fid) FROM "
                   "intersections), 0))")),
      next_road_fid(db,
                    WriteSql(writable,
                             "SELECT 1 + MAX(COALESCE((SELECT seq FROM sqlite_sequence WHERE "
                             "name = 'roads'), 0), COALESCE((SELECT MAX(fid) FROM roads), 0))")),
      extend_extent(
          db,
          WriteSql(writable,
                   "UPDATE gpkg_contents SET min_x = MIN(COALESCE(min_x, ?2), ?2), "
                   "max_x = MAX(COALESCE(max_x, ?3), ?3), min_y = MIN(COALESCE(min_y, ?4), ?4), "
                   "max_y = MAX(COALESCE(max_y, ?5), ?5), "
                   "last_change = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE table_name = ?1")),
      survey_status(db, "SELECT status FROM surveys WHERE id = ?1"),
      update_intersection_lineage(
          db,
          WriteSql(writable,
                   "UPDATE intersections SET lineage_id = ?2, persistence = ?3 WHERE fid = ?1")),
      update_road_lineage(
          db,
          WriteSql(writable, "UPDATE roads SET lineage_id = ?2, persistence = ?3 WHERE fid = ?1")),
      // CROSS JOIN keeps the R-tree as the outer loop: the planner must not
      // scan the feature table first.
      box_intersections(db,
                        StrCat("SELECT ",
                               IntersectionColumns(ship_file),
                               " FROM rtree_intersections_geom AS t CROSS JOIN intersections "
                               "AS i ON i.fid = t.id WHERE t.minx <= ?3 AND t.maxx >= ?1 AND "
                               "t.miny <= ?4 AND t.maxy >= ?2 AND (?5 = 0 OR i.survey_id = ?5)")),
      // The same with a region's own test of each candidate's R-tree box
      // (sql_functions.h), which needs only the R-tree's columns, so SQLite
      // runs it before it reads the row.
      region_intersections(db,
                           StrCat("SELECT ",
                                  IntersectionColumns(ship_file),
                                  " FROM rtree_intersections_geom AS t CROSS JOIN intersections "
                                  "AS i ON i.fid = t.id WHERE t.minx <= ?3 AND t.maxx >= ?1 AND "
                                  "t.miny <= ?4 AND t.maxy >= ?2 AND survey_box_may_touch(?6, "
                                  "t.minx, t.maxx, t.miny, t.maxy) AND (?5 = 0 OR i.survey_id = "
                                  "?5)")),
      box_roads(db,
                StrCat("SELECT ",
                       RoadColumns(ship_file),
                       " FROM rtree_roads_geom AS t CROSS JOIN roads AS r ON r.fid = t.id "
                       "WHERE t.minx <= ?3 AND t.maxx >= ?1 AND t.miny <= ?4 AND t.maxy >= ?2 "
                       "AND (?5 = 0 OR r.survey_id = ?5)")),
      survey_intersections(db,
                           StrCat("SELECT ",
                                  IntersectionColumns(ship_file),
                                  " FROM intersections AS i WHERE i.survey_id = ?1 ORDER BY "
                                  "i.fid")),
      survey_roads(db,
                   StrCat("SELECT ",
                          RoadColumns(ship_file),
                          " FROM roads AS r WHERE r.survey_id = ?1 ORDER BY r.fid")) {}

Store::Impl::Impl(const std::string& path, OpenMode mode, const StoreOptions& options)
    : writer_lock(Writable(mode) ? LockForWriting(path) : nullptr),
      db(RequireFile(path, mode), SqliteFilename(path, mode), OpenFlags(mode)) {
  options.Check();
  const bool immutable =
      mode == OpenMode::kImmutable || (mode == OpenMode::kReadOnly && OpenForReading(db, path));
  if (Writable(mode) && db.read_only()) {
    throw OutputError(StrCat(path,
                             ": the store is read-only (file permissions or medium); "
                             "cannot open it for writing"));
  }
  db.Check(internal::RegisterGeoPackageFunctions(db.get()), "registering ST_* functions");
  db.Check(internal::RegisterQueryFunctions(db.get()), "registering the query functions");
  db.Check(RegisterReadOnlyFunction(db.get()), "registering the query functions");
  // trusted_schema stays on: SQLite 3.40 counts the R-tree the GeoPackage
  // triggers write to as unsafe in a trigger without it.
  db.Exec("PRAGMA foreign_keys = ON", "configuring the connection");
  // Queries and R-tree inserts touch pages at random: with SQLite's 2 MB
  // default cache each touch was a pread (8 us a hit on a 1M-feature store).
  // Memory-mapping the file makes a cached page a plain memory read, and a
  // larger cache keeps the R-tree's inner nodes for writers. Both only
  // reserve: the cache grows as pages are used, the map is address space.
  db.Exec("PRAGMA cache_size = -65536; PRAGMA mmap_size = 2147418112", "configuring the cache");
  if (immutable) {
    // Read-only media and shipped files: nothing the file's schema names is
    // trusted to run, and every cell's size is checked as its page is read
    // (a damaged page fails its query instead of being misread).
    db.Exec("PRAGMA trusted_schema = OFF; PRAGMA cell_size_check = ON",
            "configuring the connection");
  }
  if (const auto ship = ShipVersions(db)) {
    if (Writable(mode)) {
      throw InputError(StrCat(
          path, ": a ship file (survey ship) is read-only; it cannot be opened for writing"));
    }
    ship_file = true;
    ship_format_version = ship->first;
    schema_version = ship->second;
    if (ship_format_version > kShipFormatVersion) {
      throw IncompatibleError(StrCat(path,
                                     ": ship file format version ",
                                     ship_format_version,
                                     " is newer than this survey software supports (",
                                     kShipFormatVersion,
                                     "); use a newer survey"));
    }
    if (ship_format_version < 1) {
      throw InputError(StrCat(path, ": ship file format version ", ship_format_version));
    }
    statements = std::make_unique<Statements>(db, /*ship_file=*/true, /*writable=*/false);
    return;
  }
  schema_version = ReadSchemaVersion(db);
  if (schema_version == 0 && mode != OpenMode::kCreate) {
    throw InputError(StrCat(path, ": empty file, not a survey store"));
  }
  CheckVersion(db, schema_version, mode);
  if (Writable(mode) && schema_version > 0) {
    // A damaged store must not take new writes on top of the damage (SQLite
    // notices a bad page only when a statement reads it, maybe after a
    // survey is half written): quick_check reads every page first.
    Statement check(db, "PRAGMA quick_check(1)");
    Cursor c(check);
    std::string result = c.Step() ? c.Text(0) : "no result";
    // One line: SQLite's report starts "*** in database main ***\n".
    const std::string header = "*** in database main ***\n";
    if (result.rfind(header, 0) == 0) result.erase(0, header.size());
    for (char& ch : result) ch = ch == '\n' ? ' ' : ch;
    if (result != "ok") {
      throw InputError(StrCat(path,
                              ": the store is damaged (quick_check: ",
                              result,
                              "); it takes no writes: restore it from a copy"));
    }
  }
  if (Writable(mode)) {
    // WAL: readers query while an ingest writes, and a crash leaves the last
    // committed tile. synchronous=NORMAL keeps that after a process crash
    // (kill -9); only an OS crash may lose the last commits, never
    // consistency.
    // The switch needs the file to itself for a moment, and SQLite does not
    // wait on its busy handler for it: a reader opening the store just then
    // (a fresh store is still in rollback mode) would fail the open. Retry
    // for up to 10 s.
    for (int attempt = 0;; ++attempt) {
      const int rc = sqlite3_exec(db.get(), "PRAGMA journal_mode = WAL", nullptr, nullptr, nullptr);
      const int primary = rc & 0xff;  // extended result codes are on (SQLITE_BUSY_RECOVERY, ...)
      if ((primary != SQLITE_BUSY && primary != SQLITE_LOCKED) || attempt == 1000) {
        db.Check(rc, "switching to WAL");
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    db.Exec("PRAGMA synchronous = NORMAL", "configuring the connection");
    if (options.max_size_bytes > 0) {
      const int64_t page = PragmaInt(db, "page_size");
      PragmaInt(db, StrCat("max_page_count = ", (options.max_size_bytes + page - 1) / page));
    }
    if (schema_version < CurrentSchemaVersion()) schema_version = Migrate(db);
  }
  statements = std::make_unique<Statements>(db, /*ship_file=*/false, !immutable);
}

SurveyStatus Store::Impl::RequireSurvey(SurveyId survey) {
  Cursor c(statements->survey_status);
  c.Bind(1, survey);
  SURVEY_CHECK(c.Step()) << db.path() << ": no survey with id " << survey;
  return c.Text(0) == "complete" ? SurveyStatus::kComplete : SurveyStatus::kIngesting;
}

Store::Store(const std::string& path, OpenMode mode, const StoreOptions& options)
    : impl_(std::make_unique<Impl>(path, mode, options)) {}

Store::~Store() = default;
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;

const std::string& Store::path() const { return impl_->db.path(); }
bool Store::read_only() const { return impl_->db.read_only(); }
int Store::schema_version() const { return impl_->schema_version; }
bool Store::is_ship_file() const { return impl_->ship_file; }
int Store::ship_format_version() const { return impl_->ship_format_version; }

SurveyId Store::CreateSurvey(const SurveyRecord& survey) {
  internal::CheckSurvey(survey);
  Database& db = impl_->db;
  {
    Statement valid(db, "SELECT json_valid(?1)");
    Cursor c(valid);
    c.Bind(1,
           survey.extraction_parameters_json.empty() ? std::string("{}")
                                                     : survey.extraction_parameters_json);
    SURVEY_CHECK(c.Step() && c.Int(0) == 1)
        << "extraction_parameters_json is not JSON: " << survey.extraction_parameters_json;
  }
  internal::Transaction transaction(db);
  if (auto existing = FindSurvey(survey.name)) {
    throw InputError(StrCat(db.path(),
                            ": a survey named '",
                            survey.name,
                            "' already exists (id ",
                            existing->id,
                            ", ",
                            existing->acquisition_date,
                            "); choose another name"));
  }
  Statement insert(db,
                   "INSERT INTO surveys (name, acquisition_date, sensor, source_files, gsd_m, "
                   "crs_wkt, extraction_parameters, model_hash, software_version) "
                   "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
  Cursor c(insert);
  c.Bind(1, survey.name).Bind(2, survey.acquisition_date).Bind(3, survey.sensor);
  c.Bind(4, internal::SourceFilesJson(survey.source_files))
      .Bind(5, survey.gsd_m)
      .Bind(6, survey.crs_wkt);
  c.Bind(7,
         survey.extraction_parameters_json.empty() ? std::string("{}")
                                                   : survey.extraction_parameters_json);
  c.Bind(8, survey.model_hash).Bind(9, survey.software_version).Run();
  const SurveyId id = sqlite3_last_insert_rowid(db.get());
  transaction.Commit();
  return id;
}

std::optional<SurveyRecord> Store::FindSurvey(const std::string& name) const {
  Statement s(impl_->db, StrCat("SELECT ", kSurveyColumns, " FROM surveys WHERE name = ?1"));
  Cursor c(s);
  c.Bind(1, name);
  if (!c.Step()) return std::nullopt;
  return ReadSurveyRow(c, impl_->db);
}

std::vector<SurveyRecord> Store::Surveys() const {
  Statement s(impl_->db, StrCat("SELECT ", kSurveyColumns, " FROM surveys ORDER BY id"));
  Cursor c(s);
  std::vector<SurveyRecord> surveys;
  while (c.Step()) surveys.push_back(ReadSurveyRow(c, impl_->db));
  return surveys;
}

void Store::FinishSurvey(SurveyId survey) {
  internal::Transaction transaction(impl_->db);
  if (impl_->RequireSurvey(survey) == SurveyStatus::kComplete) return;
  Statement s(impl_->db,
              "UPDATE surveys SET status = 'complete', "
              "completed_utc = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?1");
  Cursor(s).Bind(1, survey).Run();
  transaction.Commit();
}

}  // namespace survey::store

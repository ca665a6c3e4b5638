// Ship files: writing the database (schema/ship/ship_v1.sql), the manifest,
// and the aircraft's verified open path.
#include "survey/store/ship_file.h"

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <set>

#include "survey/store/schema.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"
#include "survey/util/sha256.h"

#include "geometry_blob.h"
#include "rows.h"
#include "ship_blobs.h"
#include "ship_index.h"
#include "sql_functions.h"
#include "sqlite.h"
#include "store_impl.h"

namespace survey::store {

namespace internal {
extern const char kShipSchemaSql[];  // generated from schema/ship/ship_v1.sql
}  // namespace internal

using internal::Cursor;
using internal::Database;
using internal::Statement;

namespace {

constexpr const char* kManifestFormat = "survey-ship-manifest";

int64_t Quantise(double value, double scale, double max_abs, const char* what, int64_t id) {
  const double q = std::round(value * scale);
  SURVEY_CHECK(std::isfinite(q) && std::abs(q) <= max_abs * scale)
      << what << " " << value << " of feature " << id << " is outside the ship format's range";
  return static_cast<int64_t>(q);
}

// The GeoPackage core tables and the R-trees with their triggers, as the
// store's first migration (schema/0001_init.sql) creates them: it runs on an
// in-memory database and those objects' SQL is copied from sqlite_master,
// so the two layouts cannot drift apart.
struct CoreSchema {
  std::vector<std::string> tables;  // gpkg_* core tables
  std::vector<std::string> rtrees;  // virtual tables, then triggers
  std::vector<std::array<std::string, 6>> srs_rows;
};

CoreSchema StoreCoreSchema() {
  Database memory("store schema", ":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  memory.Exec(Migrations().front().sql, "running the store's first migration");
  CoreSchema core;
  Statement s(memory,
              "SELECT type, sql FROM sqlite_master WHERE sql IS NOT NULL AND ((type = 'table' "
              "AND name IN ('gpkg_spatial_ref_sys', 'gpkg_contents', 'gpkg_geometry_columns', "
              "'gpkg_extensions')) OR (type = 'table' AND sql LIKE 'CREATE VIRTUAL TABLE%' AND "
              "name LIKE 'rtree\\_%' ESCAPE '\\') OR (type = 'trigger' AND name LIKE "
              "'rtree\\_%' ESCAPE '\\')) ORDER BY rowid");
  Cursor c(s);
  while (c.Step()) {
    const bool rtree = c.Text(0) == "trigger" || c.Text(1).rfind("CREATE VIRTUAL", 0) == 0;
    (rtree ? core.rtrees : core.tables).push_back(c.Text(1));
  }
  SURVEY_CHECK(core.tables.size() == 4 && core.rtrees.size() == 14)
      << "the store schema's GeoPackage objects: " << core.tables.size() << " tables, "
      << core.rtrees.size() << " R-tree objects";
  Statement srs(memory,
                "SELECT srs_name, srs_id, organization, organization_coordsys_id, definition, "
                "description FROM gpkg_spatial_ref_sys ORDER BY srs_id");
  Cursor r(srs);
  while (r.Step()) {
    core.srs_rows.push_back({r.Text(0), r.Text(1), r.Text(2), r.Text(3), r.Text(4), r.Text(5)});
  }
  return core;
}

void CreateSchema(Database& db) {
  const CoreSchema core = StoreCoreSchema();
  for (const std::string& sql : core.tables) db.Exec(sql, "creating the GeoPackage tables");
  Statement srs(db, "INSERT INTO gpkg_spatial_ref_sys VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  for (const auto& row : core.srs_rows) {
    Cursor c(srs);
    c.Bind(1, row[0])
        .Bind(2, static_cast<int64_t>(std::stoll(row[1])))
        .Bind(3, row[2])
        .Bind(4, static_cast<int64_t>(std::stoll(row[3])));
    c.Bind(5, row[4]).Bind(6, row[5]).Run();
  }
  db.Exec(internal::kShipSchemaSql, "creating the ship schema");
  for (const std::string& sql : core.rtrees) db.Exec(sql, "creating the R-trees");
}

void CheckContent(const ShipContent& content) {
  std::set<IntersectionId> ids;
  for (const IntersectionRecord& x : content.intersections) {
    SURVEY_CHECK(x.id > 0 && ids.insert(x.id).second) << "intersection id " << x.id;
  }
  std::set<RoadId> road_ids;
  for (const RoadRecord& r : content.roads) {
    SURVEY_CHECK(r.id > 0 && road_ids.insert(r.id).second) << "road id " << r.id;
    SURVEY_CHECK(r.polyline.size() >= 2) << "road " << r.id << ": under 2 points";
    for (const IntersectionRef& end : r.ends) {
      SURVEY_CHECK(end.tile_index < 0) << "road " << r.id << ": ends must be stored ids";
      SURVEY_CHECK(end.empty() || ids.count(end.stored_id) == 1)
          << "road " << r.id << ": end intersection " << end.stored_id << " is not shipped";
    }
  }
}

void InsertSurveys(Database& db, const ShipContent& content) {
  Statement s(db,
              "INSERT INTO surveys (id, name, acquisition_date, sensor, source_files, gsd_m, "
              "crs_wkt, extraction_parameters, model_hash, software_version, created_utc, "
              "completed_utc, status) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, "
              "?12, ?13)");
  for (const SurveyRecord& v : content.surveys) {
    Cursor c(s);
    c.Bind(1, v.id).Bind(2, v.name).Bind(3, v.acquisition_date).Bind(4, v.sensor);
    c.Bind(5, internal::SourceFilesJson(v.source_files)).Bind(6, v.gsd_m).Bind(7, v.crs_wkt);
    c.Bind(8,
           v.extraction_parameters_json.empty() ? std::string("{}") : v.extraction_parameters_json);
    c.Bind(9, v.model_hash).Bind(10, v.software_version).Bind(11, v.created_utc);
    if (v.completed_utc.empty()) {
      c.BindNull(12);
    } else {
      c.Bind(12, v.completed_utc);
    }
    c.Bind(13, std::string(v.status == SurveyStatus::kComplete ? "complete" : "ingesting")).Run();
  }
  Statement a(db,
              "INSERT INTO survey_alignments (survey_id, offset_east_m, offset_north_m, pairs, "
              "matched, reference_intersections) VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  for (const AlignmentRecord& r : content.alignments) {
    Cursor c(a);
    c.Bind(1, r.survey_id).Bind(2, r.offset_east_m).Bind(3, r.offset_north_m);
    c.Bind(4, static_cast<int64_t>(r.pairs)).Bind(5, static_cast<int64_t>(r.matched));
    c.Bind(6, static_cast<int64_t>(r.reference_intersections)).Run();
  }
}

void InsertFeatures(Database& db, const ShipContent& content) {
  std::vector<uint8_t> geometry, blob;
  internal::Envelope extent;
  Statement xs(db,
               "INSERT INTO intersections (fid, geom, survey_id, lineage_id, persistence, "
               "height_mm, n_branches, branches) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  for (const IntersectionRecord& x : content.intersections) {
    internal::WritePointBlob(x.position, &geometry, /*with_envelope=*/false);
    internal::EncodeShipBranches(x, &blob);
    extent.Extend(x.position.lon_deg, x.position.lat_deg);
    Cursor c(xs);
    c.Bind(1, x.id).Bind(2, geometry).Bind(3, x.survey_id);
    c.Bind(4, x.lineage_id == kInvalidLineageId ? x.id : x.lineage_id);
    c.Bind(5, static_cast<int64_t>(x.persistence));
    c.Bind(6, Quantise(x.height_m, 1e3, 2e6, "height_m", x.id));
    c.Bind(7, static_cast<int64_t>(x.n_branches())).Bind(8, blob).Run();
  }
  Statement extend(db,
                   "UPDATE gpkg_contents SET min_x = ?2, max_x = ?3, min_y = ?4, max_y = ?5 "
                   "WHERE table_name = ?1");
  auto set_extent = [&](const std::string& table, const internal::Envelope& e) {
    if (e.empty) return;
    Cursor c(extend);
    c.Bind(1, table).Bind(2, e.min_x).Bind(3, e.max_x).Bind(4, e.min_y).Bind(5, e.max_y).Run();
  };
  set_extent("intersections", extent);

  extent = internal::Envelope();
  Statement rs(db,
               "INSERT INTO roads (fid, geom, survey_id, lineage_id, persistence, width_cm, "
               "length_cm, spline, start_intersection, end_intersection) VALUES (?1, ?2, ?3, "
               "?4, ?5, ?6, ?7, ?8, ?9, ?10)");
  for (const RoadRecord& r : content.roads) {
    internal::WriteLineStringBlob(r.polyline, &geometry, /*with_envelope=*/false);
    internal::EncodeShipSpline(r.spline, &blob);
    for (const LonLat& p : r.polyline) extent.Extend(p.lon_deg, p.lat_deg);
    Cursor c(rs);
    c.Bind(1, r.id).Bind(2, geometry).Bind(3, r.survey_id);
    c.Bind(4, r.lineage_id == kInvalidLineageId ? r.id : r.lineage_id);
    c.Bind(5, static_cast<int64_t>(r.persistence));
    c.Bind(6, Quantise(r.width_m, 100.0, 655.35, "width_m", r.id));
    c.Bind(7, Quantise(r.length_m, 100.0, 1e9, "length_m", r.id));
    c.Bind(8, blob);
    for (int end = 0; end < 2; ++end) {
      if (r.ends[end].empty()) {
        c.BindNull(9 + end);
      } else {
        c.Bind(9 + end, r.ends[end].stored_id);
      }
    }
    c.Run();
  }
  set_extent("roads", extent);
}

// The manifest's fields are read with SQLite's JSON functions (json1 is
// built in), on an in-memory connection.
class JsonFields {
 public:
  JsonFields(const std::string& path, std::string text)
      : path_(path),
        text_(std::move(text)),
        db_(path, ":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) {
    // CASE, not AND: json_type() raises an error on text that is not JSON.
    Statement s(db_, "SELECT CASE WHEN json_valid(?1) THEN json_type(?1) = 'object' ELSE 0 END");
    Cursor c(s);
    c.Bind(1, text_);
    if (!c.Step() || c.Int(0) != 1) throw InputError(StrCat(path_, ": not a JSON object"));
  }

  bool Has(const std::string& key) {
    Statement s(db_, "SELECT json_type(?1, ?2)");
    Cursor c(s);
    c.Bind(1, text_).Bind(2, "$." + key);
    return c.Step() && !c.IsNull(0);
  }
  std::string Type(const std::string& key) {
    Statement s(db_, "SELECT json_type(?1, ?2)");
    Cursor c(s);
    c.Bind(1, text_).Bind(2, "$." + key);
    return c.Step() ? c.Text(0) : "";
  }
  std::string Text(const std::string& key) {
    Require(key, "text");
    return Extract(key).first;
  }
  int64_t Int(const std::string& key) {
    Require(key, "integer");
    // JSON integers have no range: one beyond int64 is refused, not thrown
    // as std::out_of_range.
    const std::string text = Extract(key).first;
    int64_t value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size()) Missing(key, "64-bit integer");
    return value;
  }
  double Real(const std::string& key) {
    const std::string type = Type(key);
    if (type != "real" && type != "integer") Missing(key, "number");
    return Extract(key).second;
  }
  // The value as JSON text (objects, arrays).
  std::string Json(const std::string& key) {
    Statement s(db_, "SELECT json_extract(?1, ?2)");
    Cursor c(s);
    c.Bind(1, text_).Bind(2, "$." + key);
    if (!c.Step() || c.IsNull(0)) Missing(key, "value");
    return c.Text(0);
  }
  int64_t ArrayLength(const std::string& key) {
    Require(key, "array");
    Statement s(db_, "SELECT json_array_length(?1, ?2)");
    Cursor c(s);
    c.Bind(1, text_).Bind(2, "$." + key);
    return c.Step() ? c.Int(0) : 0;
  }

 private:
  void Require(const std::string& key, const std::string& type) {
    if (Type(key) != type) Missing(key, type);
  }
  [[noreturn]] void Missing(const std::string& key, const std::string& type) {
    throw InputError(StrCat(path_, ": manifest field '", key, "' missing or not a ", type));
  }
  std::pair<std::string, double> Extract(const std::string& key) {
    Statement s(db_, "SELECT json_extract(?1, ?2)");
    Cursor c(s);
    c.Bind(1, text_).Bind(2, "$." + key);
    if (!c.Step()) return {"", 0.0};
    return {c.Text(0), c.Double(0)};
  }

  std::string path_;
  std::string text_;
  Database db_;
};

std::string ReadWholeFile(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw InputError(StrCat(path, ": cannot read (no manifest beside the file?)"));
  std::string text;
  char buffer[65536];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) text.append(buffer, n);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) throw InputError(StrCat(path, ": read error"));
  return text;
}

int64_t CountRows(Database& db, const std::string& table) {
  Statement s(db, "SELECT COUNT(*) FROM " + table);
  Cursor c(s);
  return c.Step() ? c.Int(0) : 0;
}

}  // namespace

void ShipWriteOptions::Check() const {
  const bool power_of_two = page_size_bytes > 0 && (page_size_bytes & (page_size_bytes - 1)) == 0;
  if (!power_of_two || page_size_bytes < 512 || page_size_bytes > 65536) {
    throw OptionError(
        StrCat("ship page size ", page_size_bytes, " bytes: want a power of two in [512, 65536]"));
  }
}

void WriteShipDatabase(const std::string& path,
                       const ShipContent& content,
                       const ShipWriteOptions& options) {
  options.Check();
  CheckContent(content);
  std::error_code size_ec;
  if (std::filesystem::exists(path) && std::filesystem::file_size(path, size_ec) != 0) {
    throw OutputError(StrCat(path, ": exists; a ship database is written into a new file"));
  }
  try {
    Database db(path, path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    db.Check(internal::RegisterGeoPackageFunctions(db.get()), "registering ST_* functions");
    // Built once and synced by the caller after the VACUUM: no journal
    // needed for a file nobody reads until it is complete.
    db.Exec(StrCat("PRAGMA page_size = ",
                   options.page_size_bytes,
                   "; PRAGMA journal_mode = OFF; PRAGMA synchronous = OFF"),
            "configuring the ship database");
    {
      internal::Transaction transaction(db);
      CreateSchema(db);
      Statement version(db,
                        "INSERT INTO ship_schema (id, version, store_schema_version) VALUES "
                        "(1, ?1, ?2)");
      Cursor(version)
          .Bind(1, static_cast<int64_t>(kShipFormatVersion))
          .Bind(2, static_cast<int64_t>(content.store_schema_version))
          .Run();
      InsertSurveys(db, content);
      InsertFeatures(db, content);
      transaction.Commit();
    }
    // journal_mode DELETE so the file needs no companion to be read, then
    // compacted: pages in b-tree order, no free pages.
    db.Exec("PRAGMA journal_mode = DELETE", "configuring the ship database");
    db.Exec("VACUUM", "compacting the ship database");
  } catch (const Error&) {
    std::error_code ec;
    for (const char* suffix : {"", "-journal"}) std::filesystem::remove(path + suffix, ec);
    throw;
  }
}

std::string ShipManifestPath(const std::string& ship_path) { return ship_path + ".manifest.json"; }

std::string ShipManifestJson(const ShipManifest& m) {
  JsonWriter w(2);
  w.BeginObject();
  w.Key("format").String(kManifestFormat);
  w.Key("format_version").Int(kShipManifestVersion);
  w.Key("file").String(m.file_name);
  w.Key("size_bytes").Int(m.size_bytes);
  w.Key("sha256").String(m.sha256);
  w.Key("ship_format_version").Int(m.ship_format_version);
  w.Key("store_schema_version").Int(m.store_schema_version);
  w.Key("software_version").String(m.software_version);
  w.Key("created_utc").String(m.created_utc);
  w.Key("source_store").String(m.source_store);
  w.Key("counts").BeginObject();
  w.Key("intersections").Int(m.intersections);
  w.Key("roads").Int(m.roads);
  w.Key("road_ends").Int(m.road_ends);
  w.EndObject();
  w.Key("extent");
  if (m.extent) {
    w.BeginObject();
    w.Key("lon_min_deg").Double(m.extent->lon_min_deg, 17);
    w.Key("lat_min_deg").Double(m.extent->lat_min_deg, 17);
    w.Key("lon_max_deg").Double(m.extent->lon_max_deg, 17);
    w.Key("lat_max_deg").Double(m.extent->lat_max_deg, 17);
    w.EndObject();
  } else {
    w.Null();
  }
  w.Key("surveys").BeginArray();
  for (const ShipManifest::Survey& s : m.surveys) {
    w.BeginObject().Key("id").Int(s.id).Key("name").String(s.name);
    w.Key("acquisition_date").String(s.acquisition_date).EndObject();
  }
  w.EndArray();
  w.Key("selection").RawValue(m.selection_json.empty() ? "{}" : m.selection_json);
  w.Key("sizes").BeginObject();
  w.Key("road_length_km").Double(m.road_length_km, 8);
  w.Key("region_area_km2").Double(m.region_area_km2, 8);
  w.Key("bytes_per_intersection");
  if (m.intersections > 0) {
    w.Double(static_cast<double>(m.size_bytes) / static_cast<double>(m.intersections), 6);
  } else {
    w.Null();
  }
  w.Key("bytes_per_km_road");
  if (m.road_length_km > 0) {
    w.Double(static_cast<double>(m.size_bytes) / m.road_length_km, 6);
  } else {
    w.Null();
  }
  w.Key("bytes_per_km2");
  if (m.region_area_km2 > 0) {
    w.Double(static_cast<double>(m.size_bytes) / m.region_area_km2, 6);
  } else {
    w.Null();
  }
  w.EndObject();
  w.EndObject();
  return w.str() + "\n";
}

ShipManifest ReadShipManifest(const std::string& manifest_path) {
  JsonFields f(manifest_path, ReadWholeFile(manifest_path));
  if (f.Text("format") != kManifestFormat) {
    throw InputError(
        StrCat(manifest_path, ": not a ship manifest (format is not ", kManifestFormat, ")"));
  }
  const int64_t version = f.Int("format_version");
  if (version > kShipManifestVersion) {
    throw IncompatibleError(StrCat(manifest_path,
                                   ": manifest format version ",
                                   version,
                                   " is newer than this survey software supports (",
                                   kShipManifestVersion,
                                   "); use a newer survey"));
  }
  ShipManifest m;
  m.file_name = f.Text("file");
  m.size_bytes = f.Int("size_bytes");
  m.sha256 = f.Text("sha256");
  m.ship_format_version = static_cast<int>(f.Int("ship_format_version"));
  m.store_schema_version = static_cast<int>(f.Int("store_schema_version"));
  m.software_version = f.Text("software_version");
  m.created_utc = f.Text("created_utc");
  m.source_store = f.Text("source_store");
  m.intersections = f.Int("counts.intersections");
  m.roads = f.Int("counts.roads");
  m.road_ends = f.Int("counts.road_ends");
  if (f.Type("extent") == "object") {
    m.extent = LonLatBox{f.Real("extent.lon_min_deg"),
                         f.Real("extent.lat_min_deg"),
                         f.Real("extent.lon_max_deg"),
                         f.Real("extent.lat_max_deg")};
  }
  const int64_t n = f.ArrayLength("surveys");
  for (int64_t k = 0; k < n; ++k) {
    const std::string at = StrCat("surveys[", k, "].");
    m.surveys.push_back({f.Int(at + "id"), f.Text(at + "name"), f.Text(at + "acquisition_date")});
  }
  m.selection_json = f.Has("selection") ? f.Json("selection") : "{}";
  if (f.Has("sizes.road_length_km")) m.road_length_km = f.Real("sizes.road_length_km");
  if (f.Has("sizes.region_area_km2")) m.region_area_km2 = f.Real("sizes.region_area_km2");
  if (m.size_bytes < 0 || m.sha256.size() != 64) {
    throw InputError(StrCat(manifest_path, ": manifest size or sha256 malformed"));
  }
  return m;
}

void ShipOpenOptions::Check() const {
  if (index != ShipIndex::kNone && index != ShipIndex::kPositions &&
      index != ShipIndex::kDescriptors) {
    throw OptionError(StrCat("ship index ", static_cast<int>(index), ": not a ShipIndex"));
  }
  if (max_index_memory_bytes < 0) {
    throw OptionError(StrCat("ship index memory ", max_index_memory_bytes, " bytes: want >= 0"));
  }
}

ShipIndexInfo ShipIndexOf(const Store& store) {
  ShipIndexInfo info;
  if (const auto& index = store.impl_->ship_index) {
    info.kind = index->kind();
    info.intersections = static_cast<int64_t>(index->size());
    info.memory_bytes = static_cast<int64_t>(index->memory_bytes());
  }
  return info;
}

Store OpenShipFile(const std::string& path,
                   ShipManifest* manifest_out,
                   const ShipOpenOptions& options) {
  options.Check();
  const std::string manifest_path = ShipManifestPath(path);
  if (!std::filesystem::exists(path)) throw InputError(StrCat(path, ": no such ship file"));
  if (!std::filesystem::exists(manifest_path)) {
    throw InputError(StrCat(path, ": no manifest (", manifest_path, "); not a verified ship file"));
  }
  const ShipManifest m = ReadShipManifest(manifest_path);
  const std::string name = std::filesystem::path(path).filename().string();
  if (m.file_name != name) {
    throw InputError(
        StrCat(path, ": the manifest describes '", m.file_name, "', not '", name, "'"));
  }
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(StrCat(path, ": cannot read its size: ", ec.message()));
  if (static_cast<int64_t>(size) != m.size_bytes) {
    throw InputError(StrCat(path,
                            ": ",
                            size,
                            " bytes but the manifest says ",
                            m.size_bytes,
                            " (truncated or extended): refused"));
  }
  const std::string sha256 = Sha256OfFile(path);
  if (sha256 != m.sha256) {
    throw InputError(StrCat(path,
                            ": SHA-256 ",
                            sha256,
                            " differs from the manifest's ",
                            m.sha256,
                            " (modified): refused"));
  }
  Store store(path, OpenMode::kImmutable);
  Store::Impl& impl = *store.impl_;
  if (!impl.ship_file) {
    throw InputError(StrCat(path, ": a survey store, not a ship file (survey ship makes one)"));
  }
  if (impl.ship_format_version != m.ship_format_version ||
      impl.schema_version != m.store_schema_version) {
    throw InputError(StrCat(path,
                            ": ship format ",
                            impl.ship_format_version,
                            " / store schema ",
                            impl.schema_version,
                            " but the manifest says ",
                            m.ship_format_version,
                            " / ",
                            m.store_schema_version,
                            ": refused"));
  }
  {
    Statement s(impl.db, "PRAGMA quick_check");
    Cursor c(s);
    while (c.Step()) {
      const std::string text = c.Text(0);
      if (text != "ok") throw InputError(StrCat(path, ": quick_check: ", text, ": refused"));
    }
  }
  const int64_t intersections = CountRows(impl.db, "intersections");
  const int64_t roads = CountRows(impl.db, "roads");
  if (intersections != m.intersections || roads != m.roads) {
    throw InputError(StrCat(path,
                            ": ",
                            intersections,
                            " intersections and ",
                            roads,
                            " roads but the manifest says ",
                            m.intersections,
                            " and ",
                            m.roads,
                            ": refused"));
  }
  // The largest index that fits the budget; the file's own R-tree otherwise.
  for (ShipIndex kind = options.index; kind != ShipIndex::kNone && !impl.ship_index;
       kind = kind == ShipIndex::kDescriptors ? ShipIndex::kPositions : ShipIndex::kNone) {
    impl.ship_index =
        internal::ShipIntersectionIndex::Build(impl.db, kind, options.max_index_memory_bytes);
  }
  if (manifest_out != nullptr) *manifest_out = m;
  return store;
}

ShipManifest VerifyShipFile(const std::string& path) {
  ShipManifest m;
  ShipOpenOptions options;
  options.index = ShipIndex::kNone;  // the checks only
  OpenShipFile(path, &m, options);
  return m;
}

}  // namespace survey::store

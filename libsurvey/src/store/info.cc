// The store summary, its consistency check and copies.
#include <chrono>
#include <filesystem>
#include <map>
#include <thread>

#include "survey/store/store.h"
#include "survey/util/error.h"

#include "store_impl.h"

namespace survey::store {

using internal::Cursor;
using internal::Statement;

namespace {

// Adds `count` to the field of each survey's counts that `field` selects.
template <typename Field>
void CountBy(internal::Database& db,
             const std::string& sql,
             std::map<SurveyId, SurveyCounts>* counts,
             const Field& field) {
  Statement s(db, sql);
  Cursor c(s);
  while (c.Step()) {
    SurveyCounts& entry = (*counts)[c.Int(0)];
    field(entry, c) += c.Int(1);
  }
}

}  // namespace

StoreInfo Store::Info() const {
  internal::Database& db = impl_->db;
  StoreInfo info;
  info.schema_version = impl_->schema_version;
  info.surveys = Surveys();
  std::map<SurveyId, SurveyCounts> counts;
  CountBy(db,
          "SELECT survey_id, COUNT(*) FROM intersections GROUP BY survey_id",
          &counts,
          [](SurveyCounts& e, const Cursor&) -> int64_t& { return e.intersections; });
  CountBy(db,
          "SELECT survey_id, COUNT(*) FROM intersections WHERE persistence > 1 GROUP BY survey_id",
          &counts,
          [](SurveyCounts& e, const Cursor&) -> int64_t& { return e.intersections_continuing; });
  CountBy(db,
          "SELECT survey_id, COUNT(*) FROM roads GROUP BY survey_id",
          &counts,
          [](SurveyCounts& e, const Cursor&) -> int64_t& { return e.roads; });
  CountBy(db,
          "SELECT survey_id, COUNT(*), status FROM ingest_tiles GROUP BY survey_id, status",
          &counts,
          [](SurveyCounts& e, const Cursor& c) -> int64_t& {
            return c.Text(2) == "done" ? e.tiles_done : e.tiles_failed;
          });
  for (const SurveyRecord& s : info.surveys) {
    SurveyCounts entry = counts[s.id];
    entry.survey_id = s.id;
    info.intersections += entry.intersections;
    info.roads += entry.roads;
    info.counts.push_back(entry);
  }
  // WriteTile keeps the layers' extents in gpkg_contents (as GeoPackage
  // readers expect), so the extent costs no scan.
  Statement s(db,
              "SELECT MIN(min_x), MIN(min_y), MAX(max_x), MAX(max_y) FROM gpkg_contents "
              "WHERE table_name IN ('intersections', 'roads') AND min_x IS NOT NULL");
  Cursor c(s);
  if (c.Step() && !c.IsNull(0)) {
    info.extent = LonLatBox{c.Double(0), c.Double(1), c.Double(2), c.Double(3)};
  }
  return info;
}

void Store::CopyTo(const std::string& path) const {
  if (std::filesystem::exists(path)) {
    throw OutputError(StrCat(path, ": exists; a copy of ", impl_->db.path(), " needs a new file"));
  }
  Statement s(impl_->db, "VACUUM INTO ?1");
  Cursor c(s);
  c.Bind(1, path);
  try {
    c.Run();
  } catch (const InputError& e) {
    // A read-only source reports the target's open failures as input errors.
    throw OutputError(e.what());
  }
}

void Store::ReplaceContentWith(const std::string& source_path) {
  internal::Database& db = impl_->db;
  if (db.read_only()) throw OutputError(StrCat(db.path(), ": opened read-only"));
  internal::Database source(source_path, source_path, SQLITE_OPEN_READONLY);
  sqlite3_backup* backup = sqlite3_backup_init(db.get(), "main", source.get(), "main");
  if (backup == nullptr) {
    db.Check(sqlite3_extended_errcode(db.get()), StrCat("starting to copy ", source_path));
  }
  // The destination's busy handler waits on its readers; a lock on the
  // source (nothing should hold one) is retried for as long.
  int rc = SQLITE_OK;
  for (int attempt = 0; attempt < internal::kBusyTimeoutMs / 10; ++attempt) {
    rc = sqlite3_backup_step(backup, -1);
    if ((rc & 0xff) != SQLITE_BUSY && (rc & 0xff) != SQLITE_LOCKED) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const int finished = sqlite3_backup_finish(backup);
  db.Check(rc == SQLITE_DONE ? finished : rc, StrCat("replacing the content with ", source_path));
}

std::vector<std::string> Store::CheckIntegrity() const {
  internal::Database& db = impl_->db;
  std::vector<std::string> problems;
  auto collect = [&](const std::string& sql, const std::string& label) {
    Statement s(db, sql);
    Cursor c(s);
    while (c.Step()) {
      const std::string text = c.Text(0);
      if (text != "ok") problems.push_back(label + ": " + text);
    }
  };
  collect("PRAGMA integrity_check", "integrity_check");
  collect(
      "SELECT \"table\" || ' rowid ' || rowid || ' -> ' || parent FROM pragma_foreign_key_check",
      "foreign_key_check");
  // integrity_check does not look inside R-trees (SQLite 3.40).
  collect("SELECT rtreecheck('rtree_intersections_geom')", "rtreecheck intersections");
  collect("SELECT rtreecheck('rtree_roads_geom')", "rtreecheck roads");
  // Nor does anything check an R-tree against its table: every feature needs
  // a box that holds its geometry's envelope, and every box a feature.
  for (const std::string table : {"intersections", "roads"}) {
    const std::string rtree = "rtree_" + table + "_geom";
    collect("SELECT 'feature ' || f.fid || ' has no matching R-tree box' FROM " + table +
                " AS f LEFT JOIN " + rtree +
                " AS t ON t.id = f.fid WHERE t.id IS NULL OR t.minx > ST_MinX(f.geom) OR "
                "t.maxx < ST_MaxX(f.geom) OR t.miny > ST_MinY(f.geom) OR "
                "t.maxy < ST_MaxY(f.geom) LIMIT 10",
            rtree);
    collect("SELECT 'box ' || t.id || ' has no feature' FROM " + rtree +
                " AS t WHERE NOT EXISTS "
                "(SELECT 1 FROM " +
                table + " AS f WHERE f.fid = t.id) LIMIT 10",
            rtree);
  }
  return problems;
}

}  // namespace survey::store

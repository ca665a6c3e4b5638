// Writing: one transaction per tile with its log entry, and lineage updates.
#include <GeographicLib/Geocentric.hpp>

#include "survey/store/store.h"
#include "survey/util/error.h"

#include "coding.h"
#include "coverage_rows.h"
#include "geometry_blob.h"
#include "hilbert.h"
#include "spline_blob.h"
#include "store_impl.h"
#include "validate.h"

namespace survey::store {

using internal::Cursor;
using internal::Envelope;

namespace {

const char* StatusText(TileStatus status) {
  return status == TileStatus::kDone ? "done" : "failed";
}

int64_t NextFid(internal::Statement& statement) {
  Cursor c(statement);
  c.Step();
  return c.Int(0);
}

void ExtendExtent(internal::Statement& statement, const char* table, const Envelope& e) {
  if (e.empty) return;
  Cursor c(statement);
  c.Bind(1, std::string(table)).Bind(2, e.min_x).Bind(3, e.max_x).Bind(4, e.min_y);
  c.Bind(5, e.max_y).Run();
}

// Removes an earlier failed entry of the tile (it is being redone); throws
// CheckError if the tile is already done.
void ClearTileEntry(Statements& st,
                    const std::string& path,
                    SurveyId survey,
                    const std::string& tile_key) {
  TileId failed = kInvalidTileId;
  {
    Cursor c(st.find_tile);
    c.Bind(1, survey).Bind(2, tile_key);
    if (!c.Step()) return;
    SURVEY_CHECK(c.Text(1) != "done")
        << path << ": tile '" << tile_key << "' of survey " << survey << " is already written";
    failed = c.Int(0);
  }
  Cursor(st.delete_tile).Bind(1, failed).Run();
}

TileId InsertTile(Statements& st,
                  sqlite3* db,
                  SurveyId survey,
                  const std::string& tile_key,
                  TileStatus status,
                  int64_t n_intersections,
                  int64_t n_roads,
                  const std::string& error) {
  Cursor c(st.insert_tile);
  c.Bind(1, survey).Bind(2, tile_key).Bind(3, std::string(StatusText(status)));
  c.Bind(4, n_intersections).Bind(5, n_roads);
  if (status == TileStatus::kFailed) {
    c.Bind(6, error);
  } else {
    c.BindNull(6);
  }
  c.Run();
  return sqlite3_last_insert_rowid(db);
}

// Inside the caller's transaction.
void ApplyLineages(internal::Database& db,
                   internal::Statement& statement,
                   const char* layer,
                   const std::vector<LineageUpdate>& updates) {
  for (const LineageUpdate& u : updates) {
    SURVEY_CHECK(u.persistence >= 1 && u.lineage_id > 0)
        << layer << " " << u.feature_id << ": lineage " << u.lineage_id << ", persistence "
        << u.persistence;
    Cursor c(statement);
    c.Bind(1, u.feature_id).Bind(2, u.lineage_id).Bind(3, static_cast<int64_t>(u.persistence));
    c.Run();
    SURVEY_CHECK(sqlite3_changes(db.get()) == 1)
        << db.path() << ": no " << layer << " with id " << u.feature_id;
  }
}

void UpdateLineages(internal::Database& db,
                    internal::Statement& statement,
                    const char* layer,
                    const std::vector<LineageUpdate>& updates) {
  internal::Transaction transaction(db);
  ApplyLineages(db, statement, layer, updates);
  transaction.Commit();
}

}  // namespace

std::vector<size_t> IntersectionWriteOrder(const std::vector<IntersectionRecord>& intersections) {
  std::vector<LonLat> positions(intersections.size());
  for (size_t k = 0; k < intersections.size(); ++k) positions[k] = intersections[k].position;
  return internal::HilbertOrder(positions);
}

WriteTileResult Store::WriteTile(SurveyId survey,
                                 const std::string& tile_key,
                                 const std::vector<IntersectionRecord>& intersections,
                                 const std::vector<RoadRecord>& roads,
                                 const TileCoverage* coverage) {
  for (size_t k = 0; k < intersections.size(); ++k) {
    internal::CheckIntersection(intersections[k], k);
  }
  for (size_t k = 0; k < roads.size(); ++k) internal::CheckRoad(roads[k], k, intersections.size());
  Impl& impl = *impl_;
  Statements& st = *impl.statements;
  const GeographicLib::Geocentric& earth = GeographicLib::Geocentric::WGS84();

  internal::Transaction transaction(impl.db);
  SURVEY_CHECK(impl.RequireSurvey(survey) == SurveyStatus::kIngesting)
      << path() << ": survey " << survey << " is complete; it takes no more tiles";
  ClearTileEntry(st, path(), survey, tile_key);
  WriteTileResult result;
  result.tile_id = InsertTile(st,
                              impl.db.get(),
                              survey,
                              tile_key,
                              TileStatus::kDone,
                              static_cast<int64_t>(intersections.size()),
                              static_cast<int64_t>(roads.size()),
                              "");

  // Explicit fids, so a new lineage can take its feature's id in the same
  // INSERT. They follow a Hilbert curve over the tile (hilbert.h): rows near
  // on the ground share table pages, which is what a region query reads.
  result.intersection_ids.resize(intersections.size());
  int64_t fid = NextFid(st.next_intersection_fid);
  Envelope extent;
  for (const size_t k : IntersectionWriteOrder(intersections)) {
    const IntersectionRecord& x = intersections[k];
    double ecef[3];
    earth.Forward(x.position.lat_deg, x.position.lon_deg, x.height_m, ecef[0], ecef[1], ecef[2]);
    internal::WritePointBlob(x.position, &impl.geometry_buffer);
    extent.Extend(x.position.lon_deg, x.position.lat_deg);
    Cursor c(st.insert_intersection);
    c.Bind(1, fid).Bind(2, impl.geometry_buffer).Bind(3, survey).Bind(4, result.tile_id);
    c.Bind(5, x.lineage_id == kInvalidLineageId ? fid : x.lineage_id);
    c.Bind(6, static_cast<int64_t>(x.persistence)).Bind(7, x.height_m);
    c.Bind(8, ecef[0]).Bind(9, ecef[1]).Bind(10, ecef[2]);
    c.Bind(11, static_cast<int64_t>(x.n_branches()));
    c.Bind(12, internal::FormatJsonNumbers(x.branch_azimuths_deg));
    c.Bind(13, internal::FormatJsonNumbers(x.angle_gaps_deg));
    c.Bind(14, internal::FormatJsonNumbers(x.branch_widths_m)).Run();
    result.intersection_ids[k] = fid++;
  }
  ExtendExtent(st.extend_extent, "intersections", extent);

  fid = NextFid(st.next_road_fid);
  extent = Envelope();
  for (const RoadRecord& r : roads) {
    internal::WriteLineStringBlob(r.polyline, &impl.geometry_buffer);
    internal::WriteSplineBlob(r.spline, &impl.spline_buffer);
    for (const LonLat& p : r.polyline) extent.Extend(p.lon_deg, p.lat_deg);
    Cursor c(st.insert_road);
    c.Bind(1, fid).Bind(2, impl.geometry_buffer).Bind(3, survey).Bind(4, result.tile_id);
    c.Bind(5, r.lineage_id == kInvalidLineageId ? fid : r.lineage_id);
    c.Bind(6, static_cast<int64_t>(r.persistence)).Bind(7, r.width_m).Bind(8, r.length_m);
    c.Bind(9, impl.spline_buffer).Run();
    for (int end = 0; end < 2; ++end) {
      const IntersectionRef& ref = r.ends[end];
      if (ref.empty()) continue;
      const IntersectionId target =
          ref.tile_index >= 0 ? result.intersection_ids[ref.tile_index] : ref.stored_id;
      // A stored id that does not exist fails here on the foreign key, and
      // the whole tile rolls back.
      Cursor e(st.insert_road_end);
      e.Bind(1, fid).Bind(2, static_cast<int64_t>(end)).Bind(3, target).Run();
    }
    result.road_ids.push_back(fid++);
  }
  ExtendExtent(st.extend_extent, "roads", extent);
  if (coverage) internal::WriteTileCoverage(impl.db, survey, result.tile_id, *coverage);
  transaction.Commit();
  return result;
}

void Store::RecordFailedTile(SurveyId survey,
                             const std::string& tile_key,
                             const std::string& error) {
  Impl& impl = *impl_;
  internal::Transaction transaction(impl.db);
  impl.RequireSurvey(survey);
  ClearTileEntry(*impl.statements, path(), survey, tile_key);
  InsertTile(*impl.statements, impl.db.get(), survey, tile_key, TileStatus::kFailed, 0, 0, error);
  transaction.Commit();
}

std::set<std::string> Store::CompletedTiles(SurveyId survey) const {
  std::set<std::string> keys;
  for (const TileLogEntry& e : TileLog(survey)) {
    if (e.status == TileStatus::kDone) keys.insert(e.tile_key);
  }
  return keys;
}

std::vector<TileLogEntry> Store::TileLog(SurveyId survey) const {
  internal::Statement s(impl_->db,
                        "SELECT id, tile_key, status, n_intersections, n_roads, finished_utc, "
                        "error_message FROM ingest_tiles WHERE survey_id = ?1 ORDER BY id");
  Cursor c(s);
  c.Bind(1, survey);
  std::vector<TileLogEntry> log;
  while (c.Step()) {
    TileLogEntry e;
    e.id = c.Int(0);
    e.tile_key = c.Text(1);
    e.status = c.Text(2) == "done" ? TileStatus::kDone : TileStatus::kFailed;
    e.n_intersections = c.Int(3);
    e.n_roads = c.Int(4);
    e.finished_utc = c.Text(5);
    e.error_message = c.Text(6);
    log.push_back(std::move(e));
  }
  return log;
}

void Store::UpdateIntersectionLineages(const std::vector<LineageUpdate>& updates) {
  UpdateLineages(
      impl_->db, impl_->statements->update_intersection_lineage, "intersection", updates);
}

void Store::UpdateRoadLineages(const std::vector<LineageUpdate>& updates) {
  UpdateLineages(impl_->db, impl_->statements->update_road_lineage, "road", updates);
}

void Store::RecordAlignment(const AlignmentRecord& alignment,
                            const std::vector<LineageUpdate>& intersection_updates) {
  SURVEY_CHECK(alignment.pairs >= 0 && alignment.matched >= 0 &&
               alignment.reference_intersections >= 0)
      << "alignment of survey " << alignment.survey_id << ": negative counts";
  Impl& impl = *impl_;
  internal::Transaction transaction(impl.db);
  impl.RequireSurvey(alignment.survey_id);
  ApplyLineages(
      impl.db, impl.statements->update_intersection_lineage, "intersection", intersection_updates);
  internal::Statement s(impl.db,
                        "INSERT OR REPLACE INTO survey_alignments (survey_id, offset_east_m, "
                        "offset_north_m, pairs, matched, reference_intersections) VALUES "
                        "(?1, ?2, ?3, ?4, ?5, ?6)");
  Cursor c(s);
  c.Bind(1, alignment.survey_id).Bind(2, alignment.offset_east_m);
  c.Bind(3, alignment.offset_north_m).Bind(4, static_cast<int64_t>(alignment.pairs));
  c.Bind(5, static_cast<int64_t>(alignment.matched));
  c.Bind(6, static_cast<int64_t>(alignment.reference_intersections)).Run();
  transaction.Commit();
}

std::optional<AlignmentRecord> Store::Alignment(SurveyId survey) const {
  internal::Statement s(impl_->db,
                        "SELECT offset_east_m, offset_north_m, pairs, matched, "
                        "reference_intersections FROM survey_alignments WHERE survey_id = ?1");
  Cursor c(s);
  c.Bind(1, survey);
  if (!c.Step()) return std::nullopt;
  AlignmentRecord a;
  a.survey_id = survey;
  a.offset_east_m = c.Double(0);
  a.offset_north_m = c.Double(1);
  a.pairs = static_cast<int>(c.Int(2));
  a.matched = static_cast<int>(c.Int(3));
  a.reference_intersections = static_cast<int>(c.Int(4));
  return a;
}

}  // namespace survey::store

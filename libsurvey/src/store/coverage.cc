// Tile coverage (tile_coverage) and the change layers (change_intersections,
// change_roads) of schema version 5.
#include "survey/store/coverage.h"

#include <cmath>

#include "survey/store/store.h"
#include "survey/util/error.h"

#include "coverage_rows.h"
#include "geometry_blob.h"
#include "store_impl.h"

namespace survey::store {

using internal::Cursor;

bool TileCoverage::CellOf(const LonLat& p, int* col, int* row) const {
  // Invert the 2 x 2 affine part.
  const double det = col_dlon_deg * row_dlat_deg - row_dlon_deg * col_dlat_deg;
  if (det == 0.0) return false;
  const double dx = p.lon_deg - origin.lon_deg, dy = p.lat_deg - origin.lat_deg;
  const double c = (dx * row_dlat_deg - row_dlon_deg * dy) / det;
  const double r = (col_dlon_deg * dy - dx * col_dlat_deg) / det;
  const int ci = static_cast<int>(std::floor(c + 0.5)), ri = static_cast<int>(std::floor(r + 0.5));
  if (ci < 0 || ri < 0 || ci >= cols || ri >= rows) return false;
  *col = ci;
  *row = ri;
  return true;
}

namespace internal {

void WriteTileCoverage(Database& db, SurveyId survey, TileId tile, const TileCoverage& cov) {
  const size_t n = static_cast<size_t>(cov.cols) * static_cast<size_t>(cov.rows);
  SURVEY_CHECK(cov.cols >= 1 && cov.rows >= 1 && cov.cell_m > 0 && cov.usable_pct.size() == n &&
               cov.road_pct.size() == n)
      << "tile coverage " << cov.cols << "x" << cov.rows << " with " << cov.usable_pct.size()
      << " cells";
  LonLatBox box = cov.box;
  if (box.lon_min_deg == 0 && box.lon_max_deg == 0 && box.lat_min_deg == 0 &&
      box.lat_max_deg == 0) {
    box = {1e9, 1e9, -1e9, -1e9};
    for (double c : {-0.5, cov.cols - 0.5}) {
      for (double r : {-0.5, cov.rows - 0.5}) {
        const double lon = cov.origin.lon_deg + c * cov.col_dlon_deg + r * cov.row_dlon_deg;
        const double lat = cov.origin.lat_deg + c * cov.col_dlat_deg + r * cov.row_dlat_deg;
        box.lon_min_deg = std::min(box.lon_min_deg, lon);
        box.lon_max_deg = std::max(box.lon_max_deg, lon);
        box.lat_min_deg = std::min(box.lat_min_deg, lat);
        box.lat_max_deg = std::max(box.lat_max_deg, lat);
      }
    }
  }
  // Format 1: a format byte, then per cell (row-major) usable %, road %.
  std::vector<uint8_t> blob(1 + 2 * n);
  blob[0] = 1;
  for (size_t k = 0; k < n; ++k) {
    SURVEY_CHECK(cov.usable_pct[k] <= 100 && cov.road_pct[k] <= 100) << "coverage percent";
    blob[1 + 2 * k] = cov.usable_pct[k];
    blob[2 + 2 * k] = cov.road_pct[k];
  }
  Statement s(db,
              "INSERT INTO tile_coverage (tile_id, survey_id, cols, rows, cell_m, origin_lon_deg, "
              "origin_lat_deg, col_dlon_deg, col_dlat_deg, row_dlon_deg, row_dlat_deg, "
              "min_lon_deg, min_lat_deg, max_lon_deg, max_lat_deg, cells) VALUES (?1, ?2, ?3, ?4, "
              "?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16)");
  Cursor c(s);
  c.Bind(1, tile).Bind(2, survey).Bind(3, static_cast<int64_t>(cov.cols));
  c.Bind(4, static_cast<int64_t>(cov.rows)).Bind(5, cov.cell_m).Bind(6, cov.origin.lon_deg);
  c.Bind(7, cov.origin.lat_deg).Bind(8, cov.col_dlon_deg).Bind(9, cov.col_dlat_deg);
  c.Bind(10, cov.row_dlon_deg).Bind(11, cov.row_dlat_deg).Bind(12, box.lon_min_deg);
  c.Bind(13, box.lat_min_deg).Bind(14, box.lon_max_deg).Bind(15, box.lat_max_deg);
  c.Bind(16, blob).Run();
}

}  // namespace internal

std::vector<TileCoverage> Store::Coverage(SurveyId survey) const {
  std::vector<TileCoverage> out;
  if (schema_version() < 5) return out;  // read-only open of an older store
  internal::Statement s(impl_->db,
                        "SELECT tile_id, survey_id, cols, rows, cell_m, origin_lon_deg, "
                        "origin_lat_deg, col_dlon_deg, col_dlat_deg, row_dlon_deg, row_dlat_deg, "
                        "min_lon_deg, min_lat_deg, max_lon_deg, max_lat_deg, cells FROM "
                        "tile_coverage WHERE survey_id = ?1 ORDER BY tile_id");
  Cursor c(s);
  c.Bind(1, survey);
  while (c.Step()) {
    TileCoverage t;
    t.tile_id = c.Int(0);
    t.survey_id = c.Int(1);
    t.cols = static_cast<int>(c.Int(2));
    t.rows = static_cast<int>(c.Int(3));
    t.cell_m = c.Double(4);
    t.origin = {c.Double(5), c.Double(6)};
    t.col_dlon_deg = c.Double(7);
    t.col_dlat_deg = c.Double(8);
    t.row_dlon_deg = c.Double(9);
    t.row_dlat_deg = c.Double(10);
    t.box = {c.Double(11), c.Double(12), c.Double(13), c.Double(14)};
    size_t size = 0;
    const uint8_t* blob = c.Blob(15, &size);
    const size_t n = static_cast<size_t>(t.cols) * static_cast<size_t>(t.rows);
    if (!blob || size != 1 + 2 * n || blob[0] != 1) {
      throw InputError(StrCat(path(), ": tile_coverage of tile ", t.tile_id, " is malformed"));
    }
    t.usable_pct.resize(n);
    t.road_pct.resize(n);
    for (size_t k = 0; k < n; ++k) {
      t.usable_pct[k] = blob[1 + 2 * k];
      t.road_pct[k] = blob[2 + 2 * k];
    }
    out.push_back(std::move(t));
  }
  return out;
}

void Store::WriteChanges(const std::string& from_store,
                         const std::string& from_survey,
                         const std::string& to_survey,
                         const std::vector<ChangeRow>& rows) {
  Impl& impl = *impl_;
  internal::Transaction transaction(impl.db);
  for (const char* table : {"change_intersections", "change_roads"}) {
    internal::Statement del(impl.db,
                            StrCat("DELETE FROM ",
                                   table,
                                   " WHERE from_store = ?1 AND from_survey = ?2 AND "
                                   "to_survey = ?3"));
    Cursor(del).Bind(1, from_store).Bind(2, from_survey).Bind(3, to_survey).Run();
  }
  internal::Statement insert_point(
      impl.db,
      "INSERT INTO change_intersections (geom, from_store, from_survey, to_survey, kind, change, "
      "from_id, to_id, distance_m, evidence) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
  internal::Statement insert_line(
      impl.db,
      "INSERT INTO change_roads (geom, from_store, from_survey, to_survey, kind, change, "
      "from_id, to_id, distance_m, evidence) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
  internal::Envelope points, lines;
  for (const ChangeRow& r : rows) {
    SURVEY_CHECK(r.road ? r.geometry.size() >= 2 : r.geometry.size() == 1)
        << "change row with " << r.geometry.size() << " points";
    if (r.road) {
      internal::WriteLineStringBlob(r.geometry, &impl.geometry_buffer);
      for (const LonLat& p : r.geometry) lines.Extend(p.lon_deg, p.lat_deg);
    } else {
      internal::WritePointBlob(r.geometry[0], &impl.geometry_buffer);
      points.Extend(r.geometry[0].lon_deg, r.geometry[0].lat_deg);
    }
    Cursor c(r.road ? insert_line : insert_point);
    c.Bind(1, impl.geometry_buffer).Bind(2, from_store).Bind(3, from_survey).Bind(4, to_survey);
    c.Bind(5, r.kind);
    if (r.change.empty())
      c.BindNull(6);
    else
      c.Bind(6, r.change);
    if (r.from_id > 0)
      c.Bind(7, r.from_id);
    else
      c.BindNull(7);
    if (r.to_id > 0)
      c.Bind(8, r.to_id);
    else
      c.BindNull(8);
    if (r.distance_m >= 0)
      c.Bind(9, r.distance_m);
    else
      c.BindNull(9);
    c.Bind(10, r.evidence_json).Run();
  }
  for (const auto& [table, e] :
       {std::pair<const char*, internal::Envelope&>{"change_intersections", points},
        {"change_roads", lines}}) {
    if (e.empty) continue;
    Cursor c(impl.statements->extend_extent);
    c.Bind(1, std::string(table)).Bind(2, e.min_x).Bind(3, e.max_x).Bind(4, e.min_y);
    c.Bind(5, e.max_y).Run();
  }
  transaction.Commit();
}

}  // namespace survey::store

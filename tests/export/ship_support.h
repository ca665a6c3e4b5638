// A synthetic two-survey store for the ship file tests: a street grid seen
// in two years, the second year's intersections continuing the first's
// lineages except every fifth.
#pragma once

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <string>
#include <vector>

#include "survey/store/store.h"
#include "survey/util/sha256.h"

#include "test_support.h"

namespace survey::testing {

constexpr double kGridLon0 = -94.5, kGridLat0 = 37.08;
constexpr double kGridSpacingM = 100.0;
constexpr int kGrid = 12;  // 12 x 12 intersections, 100 m apart

inline double GridDLat(double m) { return m / 111132.0; }
inline double GridDLon(double m) { return m / (111320.0 * std::cos(kGridLat0 * M_PI / 180.0)); }

inline store::LonLat GridPoint(double i, double j, double shift_m = 0.0) {
  return {kGridLon0 + GridDLon(i * kGridSpacingM + shift_m),
          kGridLat0 + GridDLat(j * kGridSpacingM + shift_m)};
}

// Intersection (i, j) of a survey: 4 branches, or 3 on the grid's edges.
inline store::IntersectionRecord GridIntersection(int i, int j, double shift_m) {
  store::IntersectionRecord x;
  x.position = GridPoint(i, j, shift_m);
  x.height_m = 290.123 + 0.01 * i;
  std::vector<double> azimuths;
  if (j < kGrid - 1) azimuths.push_back(0.3 + 0.01 * i);
  if (i < kGrid - 1) azimuths.push_back(90.2);
  if (j > 0) azimuths.push_back(180.1);
  if (i > 0) azimuths.push_back(270.0 + 0.013 * j);
  for (size_t k = 0; k < azimuths.size(); ++k) {
    const double next = azimuths[(k + 1) % azimuths.size()];
    double gap = next - azimuths[k];
    if (gap <= 0) gap += 360.0;
    x.branch_azimuths_deg.push_back(azimuths[k]);
    x.angle_gaps_deg.push_back(gap);
    x.branch_widths_m.push_back(7.0 + 0.111 * static_cast<double>(k));
  }
  return x;
}

// A straight road from grid point a to b, its centreline sampled every 1 m,
// a degree-1 spline.
inline store::RoadRecord GridRoad(const store::LonLat& a, const store::LonLat& b) {
  store::RoadRecord r;
  const double east = (b.lon_deg - a.lon_deg) / GridDLon(1.0);
  const double north = (b.lat_deg - a.lat_deg) / GridDLat(1.0);
  const double length = std::hypot(east, north);
  const int n = static_cast<int>(length);
  for (int k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / n;
    r.polyline.push_back(
        {a.lon_deg + t * (b.lon_deg - a.lon_deg), a.lat_deg + t * (b.lat_deg - a.lat_deg)});
  }
  r.width_m = 7.25;
  r.length_m = length;
  r.spline.degree = 1;
  r.spline.origin = a;
  r.spline.origin_height_m = 290.5;
  r.spline.knots_m = {0.0, 0.0, length, length};
  r.spline.control_en_m = {{0.0, 0.0}, {east, north}};
  return r;
}

// A survey record of a test store.
inline store::SurveyRecord SurveyOf(const std::string& name,
                                    const std::string& date,
                                    double gsd_m,
                                    const std::string& crs) {
  store::SurveyRecord s;
  s.name = name;
  s.acquisition_date = date;
  s.gsd_m = gsd_m;
  s.crs_wkt = crs;
  return s;
}

// One survey of the grid as one tile; returns the written ids (row-major
// intersection index -> id).
inline std::vector<store::IntersectionId> WriteGridSurvey(store::Store& store,
                                                          const std::string& name,
                                                          const std::string& date,
                                                          double shift_m) {
  const store::SurveyId id = store.CreateSurvey(SurveyOf(name, date, 0.5, "EPSG:32615"));
  std::vector<store::IntersectionRecord> xs;
  for (int j = 0; j < kGrid; ++j) {
    for (int i = 0; i < kGrid; ++i) xs.push_back(GridIntersection(i, j, shift_m));
  }
  std::vector<store::RoadRecord> roads;
  auto index = [](int i, int j) { return j * kGrid + i; };
  for (int j = 0; j < kGrid; ++j) {
    for (int i = 0; i < kGrid; ++i) {
      if (i + 1 < kGrid) {
        roads.push_back(GridRoad(xs[index(i, j)].position, xs[index(i + 1, j)].position));
        roads.back().ends[0].tile_index = index(i, j);
        roads.back().ends[1].tile_index = index(i + 1, j);
      }
      if (j + 1 < kGrid) {
        roads.push_back(GridRoad(xs[index(i, j)].position, xs[index(i, j + 1)].position));
        roads.back().ends[0].tile_index = index(i, j);
        roads.back().ends[1].tile_index = index(i, j + 1);
      }
    }
  }
  // A dead-end spur off the first intersection.
  roads.push_back(GridRoad(xs[0].position, GridPoint(-0.4, 0.0, shift_m)));
  roads.back().ends[0].tile_index = 0;
  const store::WriteTileResult written = store.WriteTile(id, "r0c0/1x1", xs, roads);
  store.FinishSurvey(id);
  return written.intersection_ids;
}

// The GeoPackage R-tree triggers name ST_* functions that a plain sqlite3
// connection lacks; stubs let an edit compile (the triggers that call them
// do not fire for the edits made here).
inline void StubFunction(sqlite3_context* context, int, sqlite3_value**) {
  sqlite3_result_int(context, 0);
}

// Writes through a raw connection (outside the Store API), as sqlite3 would.
inline void Sql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  for (const char* name : {"ST_IsEmpty", "ST_MinX", "ST_MaxX", "ST_MinY", "ST_MaxY"}) {
    sqlite3_create_function(db, name, 1, SQLITE_UTF8, nullptr, StubFunction, nullptr, nullptr);
  }
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  const std::string message = error ? error : "";
  sqlite3_free(error);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << message;
}

// year1 (2009) and year2 (2011, 0.4 m shifted): year2's intersections
// continue year1's lineages except every fifth.
inline void MakeGridStore(const std::string& path) {
  store::Store store(path, store::OpenMode::kCreate);
  const auto first = WriteGridSurvey(store, "year1", "2009-08-08", 0.0);
  const auto second = WriteGridSurvey(store, "year2", "2011-07-15", 0.4);
  std::vector<store::LineageUpdate> updates;
  for (size_t k = 0; k < second.size(); ++k) {
    if (k % 5 == 0) continue;
    updates.push_back({second[k], first[k], 2});
  }
  store::AlignmentRecord alignment;
  alignment.survey_id = 2;
  alignment.offset_east_m = -0.4;
  alignment.offset_north_m = -0.4;
  alignment.pairs = static_cast<int>(updates.size());
  alignment.matched = static_cast<int>(updates.size());
  store.RecordAlignment(alignment, updates);
}

// A test on MakeGridStore's store (store_ in tmp_), which must end as it
// began: shipping only reads it.
class GridStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = tmp_.Path("grid.gpkg");
    MakeGridStore(store_);
    store_sha256_ = Sha256OfFile(store_);
  }
  void TearDown() override { EXPECT_EQ(Sha256OfFile(store_), store_sha256_); }

  TempDir tmp_;
  std::string store_, store_sha256_;
};

}  // namespace survey::testing

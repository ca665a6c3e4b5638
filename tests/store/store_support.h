// Helpers for the store tests: sample records, raw SQL on a store file.
#pragma once

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "survey/store/store.h"

namespace survey::testing {

inline store::SurveyRecord SampleSurvey(const std::string& name) {
  store::SurveyRecord s;
  s.name = name;
  s.acquisition_date = "2009-05-12";
  s.sensor = "aerial RGB";
  s.source_files = {{"tiles/a.tif", std::string(64, 'a'), 1234}, {"tiles/b.tif", "", 0}};
  s.gsd_m = 0.3;
  s.crs_wkt = "EPSG:4326";
  s.extraction_parameters_json = "{\"knot_spacing_m\":12}";
  s.model_hash = "deadbeef";
  s.software_version = "0.1.0";
  return s;
}

// An intersection with `n` branches spread evenly from `first_azimuth_deg`.
inline store::IntersectionRecord SampleIntersection(double lon_deg,
                                                    double lat_deg,
                                                    int n = 3,
                                                    double first_azimuth_deg = 10.25) {
  store::IntersectionRecord x;
  x.position = {lon_deg, lat_deg};
  x.height_m = 300.5;
  for (int k = 0; k < n; ++k) {
    x.branch_azimuths_deg.push_back(first_azimuth_deg + k * 360.0 / n);
    x.angle_gaps_deg.push_back(360.0 / n);
    x.branch_widths_m.push_back(6.0 + 0.1 * k);
  }
  return x;
}

inline store::RoadRecord SampleRoad(const store::LonLat& a, const store::LonLat& b) {
  store::RoadRecord r;
  r.polyline = {a, {0.5 * (a.lon_deg + b.lon_deg), 0.5 * (a.lat_deg + b.lat_deg) + 1e-5}, b};
  r.width_m = 7.5;
  r.length_m = 123.25;
  r.spline.degree = 3;
  r.spline.origin = a;
  r.spline.origin_height_m = 290.0;
  r.spline.knots_m = {0, 0, 0, 0, 60, 123.25, 123.25, 123.25, 123.25};
  r.spline.control_en_m = {{0, 0}, {20, 1}, {50, 3}, {80, 2}, {123, 0}};
  return r;
}

// Random points uniformly in a box of `half_m` metres around (lon0, lat0).
inline std::vector<store::IntersectionRecord> RandomIntersections(
    int n, double lon0, double lat0, double half_m, uint32_t seed) {
  std::mt19937 rng(seed);
  const double dlat = half_m / 111320.0;
  const double dlon = dlat / std::cos(lat0 * M_PI / 180.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<store::IntersectionRecord> out;
  for (int k = 0; k < n; ++k) {
    // remainder() wraps longitudes across the antimeridian into [-180, 180].
    const double lon = std::remainder(lon0 + dlon * u(rng), 360.0);
    out.push_back(SampleIntersection(lon, lat0 + dlat * u(rng), 3 + k % 3));
  }
  return out;
}

// Raw SQL on a store file, outside the Store API (to fake old or foreign
// files); fails the test on an SQLite error.
inline void ExecSql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  const std::string message = error ? error : "";
  sqlite3_free(error);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << message << " in " << sql;
}

// The first column of the first row of a query, as text ("" if none).
inline std::string QuerySql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_stmt* stmt = nullptr;
  std::string value;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK &&
      sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK &&
      sqlite3_step(stmt) == SQLITE_ROW && sqlite3_column_text(stmt, 0) != nullptr) {
    value = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return value;
}

}  // namespace survey::testing

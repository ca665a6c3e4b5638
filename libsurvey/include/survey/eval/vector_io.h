// Reading evaluation inputs: road centrelines and junctions from any OGR
// vector file (GeoJSON, RFC 7946, usually), as WGS84 longitude/latitude.
//
// Every layer is read. LineString and MultiLineString features (any
// dimension; z and m are dropped) become centrelines, one per part; Point and
// MultiPoint features become junctions, with
//   n_branches           integer property (optional), and
//   branch_azimuths_deg  list of numbers clockwise from north (optional): an
//                        OGR real/integer list field, a single number, or a
//                        string holding a JSON array ("[10, 100.5]") or a
//                        comma-separated list.
// Other geometry types are counted in ignored_features. A layer with a CRS
// other than WGS84 is transformed to it (traditional GIS axis order: x is
// longitude); a layer without one is taken as WGS84, as RFC 7946 says.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace survey::eval {

// x = longitude, y = latitude, degrees.
using LonLat = Eigen::Vector2d;

struct JunctionRecord {
  LonLat lonlat_deg = LonLat::Zero();
  int n_branches = -1;  // -1: no property
  std::vector<double> branch_azimuths_deg;
};

struct VectorFeatures {
  std::vector<std::vector<LonLat>> lines;
  std::vector<JunctionRecord> points;
  // The OGR feature id of each line and point (for messages).
  std::vector<int64_t> line_fids, point_fids;
  int ignored_features = 0;  // features with no geometry or another type
};

// Throws InputError (naming the file) if it does not exist, is not a vector
// file OGR reads, has a property that cannot be parsed, or has coordinates
// outside longitude [-180, 180] / latitude [-90, 90].
VectorFeatures ReadVectorFeatures(const std::string& path);

// Parses a list of numbers: "[1, 2.5]", "1,2.5", "1 2.5" or "" (empty).
// Throws InputError on anything else.
std::vector<double> ParseNumberList(const std::string& text);

}  // namespace survey::eval

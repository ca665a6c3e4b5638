// Query regions of the feature store: a lon/lat box and a horizontal
// uncertainty ellipse (the onboard matcher's search region).
#pragma once

#include <Eigen/Core>

#include <vector>

#include "survey/store/records.h"

namespace survey::store {

// A box in EPSG:4326 degrees, edges included. Does not cross the
// antimeridian (lon_min_deg <= lon_max_deg).
struct LonLatBox {
  double lon_min_deg = 0.0;
  double lat_min_deg = 0.0;
  double lon_max_deg = 0.0;
  double lat_max_deg = 0.0;

  bool Contains(const LonLat& p) const {
    return p.lon_deg >= lon_min_deg && p.lon_deg <= lon_max_deg && p.lat_deg >= lat_min_deg &&
           p.lat_deg <= lat_max_deg;
  }
  // Throws OptionError unless finite, ordered and within [-180, 180] x [-90, 90].
  void Check() const;
};

// The region { p : d(p)^T C^-1 d(p) <= sigma^2 }, where d(p) is the
// (east, north) offset in metres of p from `centre` in the local tangent plane
// of the WGS84 ellipsoid at the centre (GeographicLib::LocalCartesian, both
// points on the ellipsoid, height 0), and C = covariance_en_m2. The membership
// test is exact in double precision in that plane; the plane differs from
// geodesic distances by under 1 mm for offsets below 5 km.
struct UncertaintyEllipse {
  LonLat centre;
  Eigen::Matrix2d covariance_en_m2 = Eigen::Matrix2d::Identity();  // symmetric
  double sigma = 3.0;

  // Throws OptionError unless the centre is valid, the covariance symmetric
  // positive definite and finite, sigma > 0, and the ellipse's semi-axes at
  // most kMaxSemiAxisM (larger regions are not what a matcher asks for and
  // the tangent plane stops being a good model of the ground).
  void Check() const;
  static constexpr double kMaxSemiAxisM = 50000.0;
};

// Does the polyline (segments straight in lon/lat) touch the box, edges
// included? Store::QueryRoadsBox's test of each road.
bool PolylineTouchesBox(const std::vector<LonLat>& line, const LonLatBox& box);

// Every survey, for the survey filter of the queries.
constexpr SurveyId kAllSurveys = kInvalidSurveyId;

}  // namespace survey::store

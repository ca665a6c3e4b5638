#include "ellipse.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace survey::store::internal {
namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
// Below every radius of curvature of the WGS84 ellipsoid (the smallest, at
// the equator along the meridian, is 6335 km), so metres / kRadiusM
// overestimates an angle.
constexpr double kRadiusM = 6.3e6;

const UncertaintyEllipse& Checked(const UncertaintyEllipse& ellipse) {
  ellipse.Check();
  return ellipse;
}

}  // namespace

EllipseRegion::EllipseRegion(const UncertaintyEllipse& ellipse)
    : enu_(Checked(ellipse).centre.lat_deg, ellipse.centre.lon_deg, 0.0),
      information_(ellipse.covariance_en_m2.inverse()),
      sigma2_(ellipse.sigma * ellipse.sigma),
      sigma_(ellipse.sigma) {
  const Eigen::Matrix2d& c = ellipse.covariance_en_m2;
  const double half_trace = 0.5 * (c(0, 0) + c(1, 1));
  const double lambda_min =
      half_trace - std::hypot(0.5 * (c(0, 0) - c(1, 1)), 0.5 * (c(0, 1) + c(1, 0)));
  inv_sqrt_lambda_min_ = 1.0 / std::sqrt(lambda_min);
  // The ellipse's extent along east and north: sigma * sqrt(C_ee), sigma *
  // sqrt(C_nn). Points of the plane rectangle it spans, mapped to the
  // ellipsoid: the corners and edge midpoints, each lowered by the tangent
  // plane's height above the ellipsoid (d^2 / 2R) so the geodetic position
  // is that of the ground point below.
  const double east_m = ellipse.sigma * std::sqrt(c(0, 0));
  const double north_m = ellipse.sigma * std::sqrt(c(1, 1));
  double lon_min = 1e9, lon_max = -1e9, lat_min = 1e9, lat_max = -1e9;
  for (int i = -1; i <= 1; ++i) {
    for (int j = -1; j <= 1; ++j) {
      if (i == 0 && j == 0) continue;
      const double e = i * east_m, n = j * north_m;
      double lat = 0.0, lon = 0.0, h = 0.0;
      enu_.Reverse(e, n, -(e * e + n * n) / (2.0 * kRadiusM), lat, lon, h);
      // Longitudes relative to the centre, unwrapped across the antimeridian.
      double dlon = std::remainder(lon - ellipse.centre.lon_deg, 360.0);
      lon_min = std::min(lon_min, dlon);
      lon_max = std::max(lon_max, dlon);
      lat_min = std::min(lat_min, lat);
      lat_max = std::max(lat_max, lat);
    }
  }
  // Between the sampled points the boundary's longitude and latitude bulge
  // by at most about d^2 (1 + |tan lat|) / R (meridian convergence and the
  // curvature of parallels); pad by four times that plus a centimetre.
  const double d = std::hypot(east_m, north_m);
  const double worst_lat = std::min(89.999, std::max(std::abs(lat_min), std::abs(lat_max)));
  const double tan_lat = std::tan(worst_lat / kDegPerRad);
  const double pad_m = 0.01 + 4.0 * d * d * (1.0 + tan_lat) / kRadiusM;
  const double pad_lat = pad_m / kRadiusM * kDegPerRad;
  const double pad_lon = pad_lat / std::cos(worst_lat / kDegPerRad);
  box_.lat_min_deg = std::max(-90.0, lat_min - pad_lat);
  box_.lat_max_deg = std::min(90.0, lat_max + pad_lat);
  box_.lon_min_deg = ellipse.centre.lon_deg + lon_min - pad_lon;
  box_.lon_max_deg = ellipse.centre.lon_deg + lon_max + pad_lon;
  if (box_.lon_min_deg < -180.0 || box_.lon_max_deg > 180.0 || box_.lat_max_deg >= 90.0 ||
      box_.lat_min_deg <= -90.0) {
    box_.lon_min_deg = -180.0;
    box_.lon_max_deg = 180.0;
  }
}

bool EllipseRegion::Contains(const LonLat& p) const {
  double e = 0.0, n = 0.0, u = 0.0;
  enu_.Forward(p.lat_deg, p.lon_deg, 0.0, e, n, u);
  const Eigen::Vector2d d(e, n);
  return d.dot(information_ * d) <= sigma2_;
}

bool EllipseRegion::MayTouch(double lon_min, double lon_max, double lat_min, double lat_max) const {
  const LonLat centre{0.5 * (lon_min + lon_max), 0.5 * (lat_min + lat_max)};
  double e = 0.0, n = 0.0, u = 0.0;
  enu_.Forward(centre.lat_deg, centre.lon_deg, 0.0, e, n, u);
  const Eigen::Vector2d d(e, n);
  // Every point of the box is within `reach_m` of its centre along the
  // ground (the L1 half-extent at a radius above every radius of curvature of
  // the ellipsoid, 6.4e6 m), so in the tangent plane too (a chord is shorter
  // than its arc); the Mahalanobis norm changes by at most reach /
  // sqrt(lambda_min) over that distance. The factor and the micrometre
  // absorb rounding.
  constexpr double kMaxRadiusM = 6.4e6;
  const double reach_m =
      (0.5 * (lon_max - lon_min) + 0.5 * (lat_max - lat_min)) / kDegPerRad * kMaxRadiusM;
  const double limit = sigma_ + (reach_m * (1.0 + 1e-9) + 1e-6) * inv_sqrt_lambda_min_;
  return d.dot(information_ * d) <= limit * limit;
}

}  // namespace survey::store::internal

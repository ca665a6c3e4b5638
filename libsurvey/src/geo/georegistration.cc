#include "survey/geo/georegistration.h"

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/Geodesic.hpp>

#include <cmath>

#include "survey/util/error.h"

namespace survey::geo {

Eigen::Vector3d EcefFromGeodetic(const Geodetic& geodetic) {
  Eigen::Vector3d ecef;
  GeographicLib::Geocentric::WGS84().Forward(
      geodetic.lat_deg, geodetic.lon_deg, geodetic.height_m, ecef.x(), ecef.y(), ecef.z());
  return ecef;
}

void TerrainOptions::Check() const {
  if (!std::isfinite(height_m))
    throw OptionError(StrCat("--height-m must be finite, not ", height_m));
  // With a DEM the flat height is not used.
  if (dem_path.empty() && !(height_m >= kMinHeightM && height_m <= kMaxHeightM)) {
    throw OptionError(StrCat("--height-m must be an ellipsoidal height in [",
                             kMinHeightM,
                             ", ",
                             kMaxHeightM,
                             "] metres, not ",
                             height_m));
  }
}

Georegistration::Georegistration(const raster::GeoRef& georef, const TerrainOptions& terrain)
    : georef_(georef), flat_height_m_(terrain.height_m) {
  terrain.Check();
  if (!georef.valid) {
    throw InputError("georegistration needs a georeferenced raster (a geotransform and a CRS)");
  }
  const auto& g = georef.map_from_pixel.gt;
  if (g[1] * g[5] - g[2] * g[4] == 0.0) throw InputError("the raster's geotransform is singular");
  geodetic_from_map_ = std::make_unique<raster::CrsTransform>(georef.crs_wkt, raster::Wgs84Wkt());
  map_from_geodetic_ = std::make_unique<raster::CrsTransform>(raster::Wgs84Wkt(), georef.crs_wkt);
  if (!terrain.dem_path.empty()) dem_ = std::make_unique<Dem>(terrain.dem_path);
}

Georegistration::~Georegistration() = default;
Georegistration::Georegistration(Georegistration&&) noexcept = default;
Georegistration& Georegistration::operator=(Georegistration&&) noexcept = default;

cv::Point2d Georegistration::MapFromPixel(const cv::Point2d& pixel) const {
  cv::Point2d map;
  georef_.map_from_pixel.MapFromPixel(pixel.x, pixel.y, &map.x, &map.y);
  return map;
}

cv::Point2d Georegistration::PixelFromMap(const cv::Point2d& map) const {
  cv::Point2d pixel;
  georef_.map_from_pixel.PixelFromMap(map.x, map.y, &pixel.x, &pixel.y);
  return pixel;
}

Geodetic Georegistration::GeodeticFromMap(const cv::Point2d& map) const {
  Geodetic g;
  g.lon_deg = map.x;
  g.lat_deg = map.y;
  geodetic_from_map_->Transform(&g.lon_deg, &g.lat_deg);
  if (!dem_) {
    g.height_m = flat_height_m_;
    return g;
  }
  const std::optional<double> h = dem_->HeightM(g.lon_deg, g.lat_deg);
  if (!h) {
    throw InputError(StrCat(dem_->path(),
                            ": the DEM has no height at longitude ",
                            g.lon_deg,
                            ", latitude ",
                            g.lat_deg,
                            " (outside it or nodata)"));
  }
  g.height_m = *h;
  return g;
}

Geodetic Georegistration::GeodeticFromPixel(const cv::Point2d& pixel) const {
  return GeodeticFromMap(MapFromPixel(pixel));
}

Eigen::Vector3d Georegistration::EcefFromPixel(const cv::Point2d& pixel) const {
  return EcefFromGeodetic(GeodeticFromPixel(pixel));
}

cv::Point2d Georegistration::PixelFromGeodetic(double lon_deg, double lat_deg) const {
  cv::Point2d map(lon_deg, lat_deg);
  map_from_geodetic_->Transform(&map.x, &map.y);
  return PixelFromMap(map);
}

cv::Point2d Georegistration::LonLatFromPixel(const cv::Point2d& pixel) const {
  cv::Point2d lon_lat = MapFromPixel(pixel);
  geodetic_from_map_->Transform(&lon_lat.x, &lon_lat.y);
  return lon_lat;
}

double Georegistration::AzimuthDeg(const cv::Point2d& pixel,
                                   const cv::Point2d& direction_px) const {
  const double norm = std::hypot(direction_px.x, direction_px.y);
  SURVEY_CHECK(norm > 0.0 && std::isfinite(norm)) << "azimuth of a zero or non-finite direction";
  // Geodesics one pixel forward and one pixel back along the direction: the
  // forward one's start azimuth and the backward one's end azimuth both
  // approximate the tangent at `pixel`, with first-order errors (the image
  // line's curvature on the ellipsoid) of opposite sign, so their mean is
  // exact to second order.
  const cv::Point2d step = direction_px / norm;
  const cv::Point2d here = LonLatFromPixel(pixel);
  const cv::Point2d ahead = LonLatFromPixel(pixel + step);
  const cv::Point2d behind = LonLatFromPixel(pixel - step);
  const GeographicLib::Geodesic& geod = GeographicLib::Geodesic::WGS84();
  double forward_deg = 0.0, unused = 0.0, backward_deg = 0.0;
  geod.Inverse(here.y, here.x, ahead.y, ahead.x, forward_deg, unused);
  geod.Inverse(behind.y, behind.x, here.y, here.x, unused, backward_deg);
  constexpr double kRad = M_PI / 180.0;
  const double mean_deg = std::atan2(std::sin(forward_deg * kRad) + std::sin(backward_deg * kRad),
                                     std::cos(forward_deg * kRad) + std::cos(backward_deg * kRad)) /
                          kRad;
  const double azimuth_deg = std::fmod(mean_deg + 360.0, 360.0);
  return azimuth_deg == 360.0 ? 0.0 : azimuth_deg;
}

double Georegistration::GridConvergenceDeg(const cv::Point2d& pixel) const {
  // Grid north (map +y) expressed in pixels: the inverse geotransform's
  // linear part applied to (0, 1).
  const auto& g = georef_.map_from_pixel.gt;
  const double det = g[1] * g[5] - g[2] * g[4];
  const double azimuth_deg = AzimuthDeg(pixel, cv::Point2d(-g[2] / det, g[1] / det));
  return azimuth_deg > 180.0 ? azimuth_deg - 360.0 : azimuth_deg;
}

}  // namespace survey::geo

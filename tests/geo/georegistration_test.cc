#include "survey/geo/georegistration.h"

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <gtest/gtest.h>

#include <cmath>

#include "survey/raster/raster.h"
#include "survey/util/error.h"

#include "test_support.h"

namespace survey::geo {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Difference of two azimuths in degrees, in (-180, 180].
double AngleDiff(double a_deg, double b_deg) {
  double d = std::fmod(a_deg - b_deg, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

// UTM 15N, 0.5 m pixels, origin 300 km east: 200 km west of the central
// meridian, where the grid convergence is about -1.2 degrees.
raster::GeoRef Utm15n() { return raster::GeoRef::FromEpsg(32615, 300000.0, 4110000.0, 0.5); }

const cv::Point2d kPixels[] = {{0.0, 0.0}, {100.5, 200.25}, {4000.0, 3000.0}, {-250.0, 9000.5}};

TEST(Georegistration, UtmMatchesGeographicLibForwardAndReverse) {
  const Georegistration reg(Utm15n());
  for (const cv::Point2d& px : kPixels) {
    const cv::Point2d map = reg.MapFromPixel(px);
    double lat = 0.0, lon = 0.0;
    GeographicLib::UTMUPS::Reverse(15, true, map.x, map.y, lat, lon);
    const Geodetic g = reg.GeodeticFromPixel(px);
    EXPECT_NEAR(g.lon_deg, lon, 1e-9) << px;
    EXPECT_NEAR(g.lat_deg, lat, 1e-9) << px;
    EXPECT_EQ(g.height_m, 0.0);
    // Forward: GeographicLib's easting and northing of that point.
    int zone = 0;
    bool north = false;
    double x = 0.0, y = 0.0;
    GeographicLib::UTMUPS::Forward(lat, lon, zone, north, x, y, 15);
    const cv::Point2d back = reg.PixelFromGeodetic(lon, lat);
    EXPECT_NEAR(back.x, (x - 300000.0) / 0.5, 1e-5) << px;
    EXPECT_NEAR(back.y, (4110000.0 - y) / 0.5, 1e-5) << px;
  }
}

TEST(Georegistration, ConvergenceAndNorthUpAzimuthMatchUtmGamma) {
  const Georegistration reg(Utm15n());
  for (const cv::Point2d& px : kPixels) {
    const cv::Point2d map = reg.MapFromPixel(px);
    double lat = 0.0, lon = 0.0, gamma = 0.0, k = 0.0;
    GeographicLib::UTMUPS::Reverse(15, true, map.x, map.y, lat, lon, gamma, k);
    ASSERT_LT(gamma, -1.0);  // the test point is far enough from the meridian
    EXPECT_NEAR(reg.GridConvergenceDeg(px), gamma, 1e-6) << px;
    // Pixel "up" is grid north: its true azimuth is the convergence.
    EXPECT_NEAR(AngleDiff(reg.AzimuthDeg(px, {0.0, -1.0}), gamma), 0.0, 1e-6) << px;
    EXPECT_NEAR(AngleDiff(reg.AzimuthDeg(px, {3.0, 0.0}), 90.0 + gamma), 0.0, 1e-6) << px;
    const double az = reg.AzimuthDeg(px, {0.0, -1.0});
    EXPECT_GE(az, 0.0);
    EXPECT_LT(az, 360.0);
  }
}

TEST(Georegistration, EcefMatchesGeocentric) {
  TerrainOptions terrain;
  terrain.height_m = 254.5;
  const Georegistration reg(Utm15n(), terrain);
  for (const cv::Point2d& px : kPixels) {
    const cv::Point2d map = reg.MapFromPixel(px);
    double lat = 0.0, lon = 0.0;
    GeographicLib::UTMUPS::Reverse(15, true, map.x, map.y, lat, lon);
    double x = 0.0, y = 0.0, z = 0.0;
    GeographicLib::Geocentric::WGS84().Forward(lat, lon, 254.5, x, y, z);
    const Eigen::Vector3d ecef = reg.EcefFromPixel(px);
    EXPECT_NEAR(ecef.x(), x, 1e-3);
    EXPECT_NEAR(ecef.y(), y, 1e-3);
    EXPECT_NEAR(ecef.z(), z, 1e-3);
    EXPECT_EQ(reg.GeodeticFromPixel(px).height_m, 254.5);
  }
}

TEST(Georegistration, RotatedGeotransformAddsItsRotation) {
  // Pixel "up" points 30 degrees clockwise from grid north, pixel "right"
  // 120 degrees.
  raster::GeoRef ref = Utm15n();
  const double s = 0.5, c30 = std::cos(30 * kDeg), s30 = std::sin(30 * kDeg);
  ref.map_from_pixel.gt = {300000.0, s * c30, -s * s30, 4110000.0, -s * s30, -s * c30};
  const Georegistration reg(ref);
  for (const cv::Point2d& px : kPixels) {
    const cv::Point2d map = reg.MapFromPixel(px);
    double lat = 0.0, lon = 0.0, gamma = 0.0, k = 0.0;
    GeographicLib::UTMUPS::Reverse(15, true, map.x, map.y, lat, lon, gamma, k);
    EXPECT_NEAR(AngleDiff(reg.AzimuthDeg(px, {0.0, -1.0}), 30.0 + gamma), 0.0, 1e-6) << px;
    EXPECT_NEAR(AngleDiff(reg.AzimuthDeg(px, {2.0, 0.0}), 120.0 + gamma), 0.0, 1e-6) << px;
    EXPECT_NEAR(reg.GridConvergenceDeg(px), gamma, 1e-6) << px;
    const Geodetic g = reg.GeodeticFromPixel(px);
    EXPECT_NEAR(g.lon_deg, lon, 1e-9);
    EXPECT_NEAR(g.lat_deg, lat, 1e-9);
  }
}

TEST(Georegistration, GeographicRaster) {
  // North-up EPSG:4326 at 37 N with square pixels in degrees: a degree of
  // longitude is shorter on the ground, so the pixel diagonal is not at 45.
  raster::GeoRef ref;
  ref.valid = true;
  ref.crs_wkt = raster::Wgs84Wkt();
  const double d = 4e-6;
  ref.map_from_pixel.gt = {-94.51, d, 0.0, 37.07, 0.0, -d};
  const Georegistration reg(ref);
  const cv::Point2d px(300.0, 700.0);
  const Geodetic g = reg.GeodeticFromPixel(px);
  EXPECT_NEAR(g.lon_deg, -94.51 + 300 * d, 1e-12);
  EXPECT_NEAR(g.lat_deg, 37.07 - 700 * d, 1e-12);
  EXPECT_NEAR(AngleDiff(reg.AzimuthDeg(px, {0.0, -1.0}), 0.0), 0.0, 1e-7);
  EXPECT_NEAR(AngleDiff(reg.AzimuthDeg(px, {1.0, 0.0}), 90.0), 0.0, 1e-7);
  EXPECT_NEAR(reg.GridConvergenceDeg(px), 0.0, 1e-7);
  // Local azimuth of (dlon, dlat) = atan2(N cos(lat) dlon, M dlat), with the
  // prime-vertical and meridional radii of curvature N and M.
  const double a = GeographicLib::Constants::WGS84_a();
  const double f = GeographicLib::Constants::WGS84_f();
  const double e2 = f * (2 - f);
  const double sl = std::sin(g.lat_deg * kDeg);
  const double n = a / std::sqrt(1 - e2 * sl * sl);
  const double m = a * (1 - e2) / std::pow(1 - e2 * sl * sl, 1.5);
  const double expected = std::atan2(n * std::cos(g.lat_deg * kDeg), m) / kDeg;
  EXPECT_NEAR(reg.AzimuthDeg(px, {1.0, -1.0}), expected, 1e-6);
  EXPECT_LT(expected, 40.0);  // far from 45: the check can fail
}

// A DEM in EPSG:4326 whose height is linear in longitude and latitude, so
// bilinear interpolation reproduces it exactly anywhere inside.
double DemHeight(double lon, double lat) {
  return 250.0 + 3000.0 * (lon + 94.52) + 5000.0 * (lat - 37.05);
}

std::string WriteDem(const testing::TempDir& tmp) {
  raster::GeoRef ref;
  ref.valid = true;
  ref.crs_wkt = raster::Wgs84Wkt();
  const double d = 1e-4;  // about 10 m
  ref.map_from_pixel.gt = {-94.52, d, 0.0, 37.07, 0.0, -d};
  cv::Mat heights(200, 300, CV_32FC1);
  for (int r = 0; r < heights.rows; ++r) {
    for (int c = 0; c < heights.cols; ++c) {
      heights.at<float>(r, c) =
          static_cast<float>(DemHeight(-94.52 + (c + 0.5) * d, 37.07 - (r + 0.5) * d));
    }
  }
  heights.at<float>(150, 250) = -9999.0f;  // one nodata cell
  raster::WriteOptions options;
  options.nodata = -9999.0;
  const std::string path = tmp.Path("dem.tif");
  raster::WriteGeoTiff(path, heights, ref, options);
  return path;
}

TEST(Georegistration, HeightsFromDemInAnotherCrs) {
  testing::TempDir tmp;
  TerrainOptions terrain;
  terrain.dem_path = WriteDem(tmp);
  terrain.height_m = 1e6;  // ignored when a DEM is given
  // The imagery is in UTM 15N near -94.51, 37.06; the DEM in degrees.
  int zone = 0;
  bool north = false;
  double x0 = 0.0, y0 = 0.0;
  GeographicLib::UTMUPS::Forward(37.065, -94.515, zone, north, x0, y0, 15);
  const Georegistration reg(raster::GeoRef::FromEpsg(32615, x0, y0, 0.5), terrain);
  for (const cv::Point2d& px : {cv::Point2d(0, 0), cv::Point2d(1234.5, 987.25)}) {
    const Geodetic g = reg.GeodeticFromPixel(px);
    EXPECT_NEAR(g.height_m, DemHeight(g.lon_deg, g.lat_deg), 2e-3) << px;
    double x = 0.0, y = 0.0, z = 0.0;
    GeographicLib::Geocentric::WGS84().Forward(g.lat_deg, g.lon_deg, g.height_m, x, y, z);
    EXPECT_NEAR((reg.EcefFromPixel(px) - Eigen::Vector3d(x, y, z)).norm(), 0.0, 1e-6);
  }
  // Off the DEM (30 km east) and on its nodata cell: refused.
  EXPECT_THROW(reg.GeodeticFromPixel({60000.0, 0.0}), InputError);
  const cv::Point2d hole = reg.PixelFromGeodetic(-94.52 + 250.5e-4, 37.07 - 150.5e-4);
  EXPECT_THROW(reg.GeodeticFromPixel(hole), InputError);
  // The DEM alone: edge samples extend over the outer half pixel.
  const Dem dem(terrain.dem_path);
  EXPECT_NEAR(*dem.HeightM(-94.52 + 0.2e-4, 37.07 - 0.2e-4),
              DemHeight(-94.52 + 0.5e-4, 37.07 - 0.5e-4),
              2e-3);
  EXPECT_FALSE(dem.HeightM(-94.53, 37.06).has_value());
}

TEST(Georegistration, RefusesBadInput) {
  EXPECT_THROW(Georegistration(raster::GeoRef()), InputError);
  raster::GeoRef singular = Utm15n();
  singular.map_from_pixel.gt = {0, 1, 1, 0, 1, 1};
  EXPECT_THROW(Georegistration{singular}, InputError);
  TerrainOptions terrain;
  terrain.dem_path = "/nonexistent/dem.tif";
  EXPECT_THROW(Georegistration(Utm15n(), terrain), InputError);
}

// gdalinfo's corner coordinates of the three 2009 tiles (upper left, upper
// right, lower left, lower right; 7 decimals).
struct Corners {
  const char* file;
  double lon_lat[4][2];
};
const Corners kJoplin2009[] = {
    {"joplin_2009_tile0_wgs84.tif",
     {{-94.5092534, 37.0656454},
      {-94.5040572, 37.0657114},
      {-94.5091710, 37.0614813},
      {-94.5039748, 37.0615473}}},
    {"joplin_2009_tile1_wgs84.tif",
     {{-94.5040571, 37.0657115},
      {-94.4988609, 37.0657772},
      {-94.5039750, 37.0615473},
      {-94.4987788, 37.0616130}}},
    {"joplin_2009_tile2_wgs84.tif",
     {{-94.4988607, 37.0657772},
      {-94.4936645, 37.0658428},
      {-94.4987789, 37.0616130},
      {-94.4935827, 37.0616786}}},
};

TEST(Georegistration, JoplinTilesMatchGdalinfoCornersAndAbut) {
  std::vector<std::unique_ptr<Georegistration>> regs;
  for (const Corners& tile : kJoplin2009) {
    SURVEY_REQUIRE_DATA(path, std::string("joplin/tiles/") + tile.file);
    const raster::RasterReader reader(path);
    ASSERT_FALSE(reader.info().georef.map_from_pixel.IsNorthUp());
    regs.push_back(std::make_unique<Georegistration>(reader.info().georef));
    const cv::Point2d corners[4] = {{0, 0}, {1024, 0}, {0, 1024}, {1024, 1024}};
    for (int i = 0; i < 4; ++i) {
      const Geodetic g = regs.back()->GeodeticFromPixel(corners[i]);
      EXPECT_NEAR(g.lon_deg, tile.lon_lat[i][0], 6e-8) << tile.file << " corner " << i;
      EXPECT_NEAR(g.lat_deg, tile.lon_lat[i][1], 6e-8) << tile.file << " corner " << i;
      const cv::Point2d back = regs.back()->PixelFromGeodetic(g.lon_deg, g.lat_deg);
      EXPECT_NEAR(cv::norm(back - corners[i]), 0.0, 1e-6);
    }
  }
  // Each tile's east edge lies on the next tile's west edge (the tiles were
  // fitted independently: within a few centimetres).
  const GeographicLib::Geodesic& geod = GeographicLib::Geodesic::WGS84();
  for (int t = 0; t + 1 < 3; ++t) {
    for (double y : {0.0, 512.0, 1024.0}) {
      const Geodetic east = regs[t]->GeodeticFromPixel({1024.0, y});
      const Geodetic west = regs[t + 1]->GeodeticFromPixel({0.0, y});
      double s12 = 0.0;
      geod.Inverse(east.lat_deg, east.lon_deg, west.lat_deg, west.lon_deg, s12);
      EXPECT_LT(s12, 0.1) << "tiles " << t << "/" << t + 1 << " at row " << y;
    }
  }
  // The tiles' pixel "up" is UTM 15N's grid north there (about 0.9 degrees
  // west of true north: the tiles were cut from UTM imagery), and pixel
  // "right" is perpendicular to it on the ground.
  const cv::Point2d centre(512, 512);
  const Geodetic g = regs[1]->GeodeticFromPixel(centre);
  int zone = 0;
  bool north = false;
  double x = 0.0, y = 0.0, gamma = 0.0, k = 0.0;
  GeographicLib::UTMUPS::Forward(g.lat_deg, g.lon_deg, zone, north, x, y, gamma, k, 15);
  const double up = regs[1]->AzimuthDeg(centre, {0, -1});
  EXPECT_NEAR(AngleDiff(up, gamma), 0.0, 0.02);
  EXPECT_NEAR(AngleDiff(regs[1]->AzimuthDeg(centre, {1, 0}), up + 90.0), 0.0, 0.05);
}

}  // namespace
}  // namespace survey::geo

// Ground scale (GeoRef::GsdMetres) in CRSs whose unit is not a ground metre,
// against GeographicLib's geodesic computed independently of PROJ: Web
// Mercator (EPSG:3857) map units shrink by about cos(latitude) on the ground,
// degrees (EPSG:4326) by the meridian and parallel radii; and the band
// mappings of raster::MapToLayout.
#include <GeographicLib/Geodesic.hpp>
#include <gtest/gtest.h>

#include <cmath>

#include "survey/raster/georef.h"
#include "survey/raster/raster.h"
#include "survey/util/error.h"

namespace survey::raster {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kWgs84A = 6378137.0;

// Web Mercator's inverse, as EPSG:3857 defines it (spherical formulas on
// WGS84 geodetic coordinates): lon = x / a, lat = atan(sinh(y / a)).
void MercatorToGeodetic(double x, double y, double* lon, double* lat) {
  *lon = x / kWgs84A / kDeg;
  *lat = std::atan(std::sinh(y / kWgs84A)) / kDeg;
}

// Square root of the area of one pixel at (px, py) of a north-up raster, from
// GeographicLib's geodesic lengths of its two edges.
template <typename ToGeodetic>
double GeodesicPixelSize(const GeoRef& ref, double px, double py, ToGeodetic to_geodetic) {
  double x0, y0, x1, y1, x2, y2;
  ref.map_from_pixel.MapFromPixel(px, py, &x0, &y0);
  ref.map_from_pixel.MapFromPixel(px + 1, py, &x1, &y1);
  ref.map_from_pixel.MapFromPixel(px, py + 1, &x2, &y2);
  double lon0, lat0, lon1, lat1, lon2, lat2;
  to_geodetic(x0, y0, &lon0, &lat0);
  to_geodetic(x1, y1, &lon1, &lat1);
  to_geodetic(x2, y2, &lon2, &lat2);
  const GeographicLib::Geodesic& g = GeographicLib::Geodesic::WGS84();
  double sx, sy;
  g.Inverse(lat0, lon0, lat1, lon1, sx);
  g.Inverse(lat0, lon0, lat2, lon2, sy);
  return std::sqrt(sx * sy);
}

TEST(GroundScale, WebMercatorAt22SouthMatchesGeographicLib) {
  // A 0.2986 m (map units) tile centred at 22 deg S, 43 deg W.
  const double pixel = 0.2986;
  const double cx = -43.0 * kDeg * kWgs84A;
  const double cy = kWgs84A * std::asinh(std::tan(-22.0 * kDeg));
  const int w = 1024, h = 1024;
  GeoRef ref = GeoRef::FromEpsg(3857, cx - 0.5 * w * pixel, cy + 0.5 * h * pixel, pixel);
  const double gsd = ref.GsdMetres(w, h);
  const double expected = GeodesicPixelSize(ref, 0.5 * w, 0.5 * h, MercatorToGeodetic);
  EXPECT_NEAR(gsd, expected, 1e-5 * expected) << "geodesic at the window centre";
  // The figure: 0.2986 map units are 0.277 m on the ground (cos 22
  // deg = 0.927 on the sphere; 0.2762 m on the ellipsoid).
  EXPECT_NEAR(gsd, 0.277, 0.0015);
  EXPECT_LT(gsd, 0.93 * pixel);

  // Another window of a (tall) Web Mercator raster has its own scale: 1000
  // km further south the map unit is shorter on the ground.
  const double south_row = 1.0e6 / pixel;
  const GeoRef window = ref.OfWindow(0, static_cast<int>(south_row));
  const double gsd_south = window.GsdMetres(w, h);
  const double expected_south = GeodesicPixelSize(window, 0.5 * w, 0.5 * h, MercatorToGeodetic);
  EXPECT_NEAR(gsd_south, expected_south, 1e-5 * expected_south);
  EXPECT_LT(gsd_south, gsd - 0.005);
}

TEST(GroundScale, GeographicDegreesMatchGeographicLib) {
  // 4.55e-6 deg pixels (the Adelaide tile of ../shared/data) at 34.6 deg S
  // and at 60 deg N: the metres of a degree of longitude halve.
  for (const double lat : {-34.6, 0.0, 60.0}) {
    const double d = 4.5476e-6;
    const int w = 1024, h = 1024;
    GeoRef ref;
    ref.valid = true;
    ref.crs_wkt = Wgs84Wkt();
    ref.map_from_pixel.gt = {138.6 - 0.5 * w * d, d, 0.0, lat + 0.5 * h * d, 0.0, -d};
    const double gsd = ref.GsdMetres(w, h);
    const double expected =
        GeodesicPixelSize(ref, 0.5 * w, 0.5 * h, [](double x, double y, double* lon, double* la) {
          *lon = x;
          *la = y;
        });
    EXPECT_NEAR(gsd, expected, 1e-5 * expected) << "latitude " << lat;
  }
}

TEST(BandMapping, RgbnToRgbAndColourToGray) {
  Image rgbn;
  rgbn.layout = BandLayout::kRgbNir;
  rgbn.colour = cv::Mat(2, 2, CV_8UC3, cv::Scalar(30, 120, 200));  // B, G, R
  rgbn.nir = cv::Mat(2, 2, CV_8UC1, cv::Scalar(250));
  rgbn.valid = cv::Mat(2, 2, CV_8UC1, cv::Scalar(255));
  EXPECT_TRUE(CanMapLayout(BandLayout::kRgbNir, BandLayout::kRgb));
  EXPECT_TRUE(CanMapLayout(BandLayout::kRgb, BandLayout::kGray));
  EXPECT_TRUE(CanMapLayout(BandLayout::kRgbNir, BandLayout::kGray));
  EXPECT_FALSE(CanMapLayout(BandLayout::kGray, BandLayout::kRgb));
  EXPECT_FALSE(CanMapLayout(BandLayout::kRgb, BandLayout::kRgbNir));
  EXPECT_FALSE(CanMapLayout(BandLayout::kGray, BandLayout::kRgbNir));

  Image rgb = rgbn;
  MapToLayout(&rgb, BandLayout::kRgb);
  EXPECT_EQ(rgb.layout, BandLayout::kRgb);
  EXPECT_TRUE(rgb.nir.empty());
  EXPECT_EQ(rgb.colour.at<cv::Vec3b>(1, 1), cv::Vec3b(30, 120, 200)) << "bands 1-3 as they were";

  Image gray = rgbn;
  MapToLayout(&gray, BandLayout::kGray);
  EXPECT_EQ(gray.layout, BandLayout::kGray);
  EXPECT_EQ(gray.colour.type(), CV_8UC1);
  // Rec. 601: 0.299 * 200 + 0.587 * 120 + 0.114 * 30 = 133.66.
  EXPECT_EQ(gray.colour.at<uint8_t>(0, 1), 134);
  EXPECT_EQ(gray.valid.at<uint8_t>(0, 1), 255);

  try {
    MapToLayout(&gray, BandLayout::kRgb);
    FAIL() << "gray cannot become colour";
  } catch (const IncompatibleError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'gray'"), std::string::npos) << m;
    EXPECT_NE(m.find("'rgb'"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace survey::raster

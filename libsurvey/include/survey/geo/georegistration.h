// Georegistration of a raster: pixel -> map CRS -> geodetic (WGS84 longitude,
// latitude, ellipsoidal height) -> ECEF (WGS84 geocentric), and azimuths
// relative to true north.
//
// Frames and conventions:
//   pixel     (x right, y down), (0, 0) the top-left corner of the top-left
//             pixel (GDAL); fractional positions allowed.
//   map       the raster's CRS in traditional GIS axis order (easting or
//             longitude first), whatever the CRS's official order.
//   geodetic  WGS84 longitude and latitude in degrees, height in metres above
//             the WGS84 ellipsoid. A map CRS on another datum is converted by
//             PROJ's default transformation.
//   ECEF      WGS84 earth-centred earth-fixed metres (GeographicLib::Geocentric).
//   azimuth   degrees clockwise from true north, in [0, 360).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <memory>
#include <string>

#include "survey/geo/dem.h"
#include "survey/raster/georef.h"

namespace survey::geo {

struct Geodetic {
  double lon_deg = 0.0;
  double lat_deg = 0.0;
  double height_m = 0.0;  // above the WGS84 ellipsoid
};

// The terrain the imagery is draped on.
struct TerrainOptions {
  double height_m = 0.0;  // flat terrain: its ellipsoidal height, metres
  std::string dem_path;   // when not empty, heights come from this DEM (dem.h)

  // Throws OptionError naming the option: --height-m finite and, without a
  // DEM, in [kMinHeightM, kMaxHeightM] (below the Dead Sea shore to above
  // Everest).
  void Check() const;
  static constexpr double kMinHeightM = -1000.0;
  static constexpr double kMaxHeightM = 10000.0;
};

// WGS84 geodetic to ECEF metres.
Eigen::Vector3d EcefFromGeodetic(const Geodetic& geodetic);

// Maps the pixels of one georeferenced raster (any CRS, rotated geotransforms
// allowed). Not thread-safe (GDAL/PROJ transforms, the DEM's dataset): use
// one per thread; building one is cheap.
class Georegistration {
 public:
  // Throws InputError if the georef is invalid, its geotransform singular,
  // its CRS has no transformation to WGS84, or the DEM cannot be opened.
  explicit Georegistration(const raster::GeoRef& georef, const TerrainOptions& terrain = {});
  ~Georegistration();
  Georegistration(Georegistration&&) noexcept;
  Georegistration& operator=(Georegistration&&) noexcept;

  const raster::GeoRef& georef() const { return georef_; }

  cv::Point2d MapFromPixel(const cv::Point2d& pixel) const;
  cv::Point2d PixelFromMap(const cv::Point2d& map) const;

  // Throws InputError if the point cannot be transformed, or (with a DEM)
  // the DEM has no height there.
  Geodetic GeodeticFromPixel(const cv::Point2d& pixel) const;
  Geodetic GeodeticFromMap(const cv::Point2d& map) const;
  Eigen::Vector3d EcefFromPixel(const cv::Point2d& pixel) const;

  // Pixel position of a WGS84 longitude and latitude (height ignored: the
  // raster is orthorectified). Throws InputError if it cannot be transformed.
  cv::Point2d PixelFromGeodetic(double lon_deg, double lat_deg) const;

  // True-north azimuth of the direction `direction_px` (pixel space, need not
  // be unit length, must not be zero) at the pixel position `pixel`. Covers
  // the geotransform's rotation and shear, the CRS's grid convergence and a
  // geographic CRS's unequal degree lengths. Throws InputError as above.
  double AzimuthDeg(const cv::Point2d& pixel, const cv::Point2d& direction_px) const;

  // Grid convergence at `pixel`: the true-north azimuth of the map CRS's grid
  // north (+y), in (-180, 180]; GeographicLib's gamma for UTM, 0 for a
  // geographic CRS. Azimuth from north = grid azimuth + convergence.
  double GridConvergenceDeg(const cv::Point2d& pixel) const;

 private:
  // Longitude and latitude only, without the terrain lookup.
  cv::Point2d LonLatFromPixel(const cv::Point2d& pixel) const;

  raster::GeoRef georef_;
  double flat_height_m_ = 0.0;
  std::unique_ptr<raster::CrsTransform> geodetic_from_map_;
  std::unique_ptr<raster::CrsTransform> map_from_geodetic_;
  std::unique_ptr<Dem> dem_;  // null: flat terrain at flat_height_m_
};

}  // namespace survey::geo

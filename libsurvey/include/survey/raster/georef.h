// Georeferencing of a raster: an affine geotransform (GDAL convention, may
// carry rotation terms) plus the CRS as WKT.
#pragma once

#include <array>
#include <string>

namespace survey::raster {

// map = (gt[0] + px * gt[1] + py * gt[2], gt[3] + px * gt[4] + py * gt[5])
// where (px, py) are pixel coordinates with (0, 0) at the top-left corner of
// the top-left pixel (GDAL's convention). Units are those of the CRS.
struct GeoTransform {
  std::array<double, 6> gt{0.0, 1.0, 0.0, 0.0, 0.0, 1.0};

  void MapFromPixel(double px, double py, double* mx, double* my) const;
  // Throws CheckError if the transform is singular.
  void PixelFromMap(double mx, double my, double* px, double* py) const;
  bool IsNorthUp() const { return gt[2] == 0.0 && gt[4] == 0.0; }
};

struct GeoRef {
  bool valid = false;  // false: no geotransform or no CRS
  GeoTransform map_from_pixel;
  std::string crs_wkt;  // OGC WKT of the CRS; empty when unknown

  // Ground sampling distance in metres per pixel at the centre of a raster of
  // the given size: the square root of the area of one pixel on the ellipsoid
  // (geodesic lengths of the two pixel edges, GeographicLib), so it works for
  // projected and geographic CRSs alike. Throws InputError if !valid.
  double GsdMetres(int width_px, int height_px) const;

  // True when the CRS is geographic (degrees of longitude and latitude).
  bool IsGeographic() const;

  // The georeference of the window of this raster that starts at pixel
  // (col, row): the same transform with its origin moved there.
  GeoRef OfWindow(int col, int row) const;

  // A georeference for a projected EPSG code with a north-up transform.
  static GeoRef FromEpsg(int epsg, double origin_x, double origin_y, double pixel_size);
};

}  // namespace survey::raster

#include <memory>

namespace survey::raster {

// Transforms coordinates between two CRSs through GDAL/PROJ, always in the
// traditional GIS axis order (x = easting or longitude, y = northing or
// latitude), whatever the CRS's official axis order.
class CrsTransform {
 public:
  // Throws InputError if either CRS cannot be parsed or no transform exists.
  CrsTransform(const std::string& source_wkt, const std::string& target_wkt);
  ~CrsTransform();
  CrsTransform(const CrsTransform&) = delete;
  CrsTransform& operator=(const CrsTransform&) = delete;

  // Throws InputError if the point cannot be transformed.
  void Transform(double* x, double* y) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// WKT of WGS84 geographic coordinates (EPSG:4326).
std::string Wgs84Wkt();
// WKT of an EPSG code. Throws InputError if unknown.
std::string WktFromEpsg(int epsg);

}  // namespace survey::raster

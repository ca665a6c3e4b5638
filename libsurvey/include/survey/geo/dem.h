// A digital elevation model read from a raster in any CRS, sampled on demand.
#pragma once

#include <memory>
#include <optional>
#include <string>

namespace survey::geo {

// Heights of a single-band DEM raster GDAL reads, in any georeferenced CRS
// (geotransform rotation allowed). Values are taken as ellipsoidal heights
// above WGS84 in metres, after the band's scale and offset; a DEM of
// orthometric heights (SRTM, Copernicus: EGM96/EGM2008) must be converted
// first, e.g. `gdalwarp -s_srs EPSG:4326+5773 -t_srs EPSG:4979`.
// Each sample reads its 2x2 neighbourhood through GDAL's block cache, so the
// DEM is never loaded whole. Not thread-safe: use one Dem per thread.
class Dem {
 public:
  // Throws InputError if the file is missing, not a raster, not
  // georeferenced or has more than one band.
  explicit Dem(const std::string& path);
  ~Dem();
  Dem(const Dem&) = delete;
  Dem& operator=(const Dem&) = delete;

  // Bilinear height between pixel centres (the edge value in the outer half
  // pixel) at a WGS84 longitude and latitude in degrees; nullopt outside the
  // DEM or where a contributing sample is nodata. Throws InputError if GDAL
  // fails to read the DEM.
  std::optional<double> HeightM(double lon_deg, double lat_deg) const;

  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
};

}  // namespace survey::geo

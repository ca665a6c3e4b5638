#include "survey/geo/dem.h"

#include <cpl_error.h>
#include <gdal_priv.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "survey/raster/gdal.h"
#include "survey/raster/georef.h"
#include "survey/util/error.h"

namespace survey::geo {

struct Dem::Impl {
  GDALDataset* dataset = nullptr;
  GDALRasterBand* band = nullptr;
  int width = 0;
  int height = 0;
  raster::GeoTransform map_from_pixel;
  std::unique_ptr<raster::CrsTransform> map_from_geodetic;
  bool has_nodata = false;
  double nodata = 0.0;
  double scale = 1.0;
  double offset = 0.0;
  ~Impl() {
    if (dataset) GDALClose(dataset);
  }
};

Dem::Dem(const std::string& path) : impl_(std::make_unique<Impl>()), path_(path) {
  raster::EnsureGdalRegistered();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(StrCat(path, ": no such DEM file"));
  }
  CPLErrorReset();
  impl_->dataset = static_cast<GDALDataset*>(
      GDALOpenEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (impl_->dataset == nullptr) {
    throw InputError(StrCat(path, ": not a DEM raster GDAL can read", raster::LastGdalError()));
  }
  GDALDataset* ds = impl_->dataset;
  if (ds->GetRasterCount() != 1) {
    throw InputError(StrCat(path, ": a DEM has one band, this one has ", ds->GetRasterCount()));
  }
  double gt[6];
  const char* wkt = ds->GetProjectionRef();
  if (ds->GetGeoTransform(gt) != CE_None || wkt == nullptr || *wkt == '\0') {
    throw InputError(StrCat(path, ": the DEM is not georeferenced (no geotransform or CRS)"));
  }
  std::copy(gt, gt + 6, impl_->map_from_pixel.gt.begin());
  if (gt[1] * gt[5] - gt[2] * gt[4] == 0.0) {
    throw InputError(StrCat(path, ": the DEM's geotransform is singular"));
  }
  impl_->map_from_geodetic = std::make_unique<raster::CrsTransform>(raster::Wgs84Wkt(), wkt);
  impl_->width = ds->GetRasterXSize();
  impl_->height = ds->GetRasterYSize();
  impl_->band = ds->GetRasterBand(1);
  int has = 0;
  impl_->nodata = impl_->band->GetNoDataValue(&has);
  impl_->has_nodata = has != 0;
  impl_->scale = impl_->band->GetScale();
  impl_->offset = impl_->band->GetOffset();
}

Dem::~Dem() = default;

std::optional<double> Dem::HeightM(double lon_deg, double lat_deg) const {
  const Impl& d = *impl_;
  double x = lon_deg, y = lat_deg;
  d.map_from_geodetic->Transform(&x, &y);
  double px = 0.0, py = 0.0;
  d.map_from_pixel.PixelFromMap(x, y, &px, &py);
  if (!(px >= 0.0 && px <= d.width && py >= 0.0 && py <= d.height)) return std::nullopt;
  // Samples sit at pixel centres; a DEM one pixel wide or high degenerates to
  // linear (or constant) interpolation along that axis.
  const int nx = std::min(2, d.width);
  const int ny = std::min(2, d.height);
  const double u = std::clamp(px - 0.5, 0.0, d.width - 1.0);
  const double v = std::clamp(py - 0.5, 0.0, d.height - 1.0);
  const int x0 = std::min(static_cast<int>(u), d.width - nx);
  const int y0 = std::min(static_cast<int>(v), d.height - ny);
  const double fx = nx == 2 ? u - x0 : 0.0;
  const double fy = ny == 2 ? v - y0 : 0.0;
  double samples[4] = {0.0, 0.0, 0.0, 0.0};
  CPLErrorReset();
  if (d.band->RasterIO(GF_Read,
                       x0,
                       y0,
                       nx,
                       ny,
                       samples,
                       nx,
                       ny,
                       GDT_Float64,
                       sizeof(double),
                       2 * sizeof(double)) != CE_None) {
    throw InputError(StrCat(path_, ": cannot read the DEM", raster::LastGdalError()));
  }
  const double weights[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  double height = 0.0;
  for (int i = 0; i < 4; ++i) {
    if (weights[i] == 0.0) continue;
    const double s = samples[i];
    const bool is_nodata = d.has_nodata && (std::isnan(d.nodata) ? std::isnan(s) : s == d.nodata);
    if (is_nodata || !std::isfinite(s)) return std::nullopt;
    height += weights[i] * s;
  }
  return height * d.scale + d.offset;
}

}  // namespace survey::geo

#include "survey/raster/georef.h"

#include <GeographicLib/Geodesic.hpp>
#include <ogr_spatialref.h>

#include <cmath>

#include "survey/util/error.h"

namespace survey::raster {

void GeoTransform::MapFromPixel(double px, double py, double* mx, double* my) const {
  *mx = gt[0] + px * gt[1] + py * gt[2];
  *my = gt[3] + px * gt[4] + py * gt[5];
}

void GeoTransform::PixelFromMap(double mx, double my, double* px, double* py) const {
  const double det = gt[1] * gt[5] - gt[2] * gt[4];
  SURVEY_CHECK(det != 0.0) << "singular geotransform";
  const double dx = mx - gt[0];
  const double dy = my - gt[3];
  *px = (gt[5] * dx - gt[2] * dy) / det;
  *py = (-gt[4] * dx + gt[1] * dy) / det;
}

namespace {

OGRSpatialReference ParseSrs(const std::string& wkt) {
  OGRSpatialReference srs;
  if (wkt.empty() || srs.SetFromUserInput(wkt.c_str()) != OGRERR_NONE) {
    throw InputError(StrCat("cannot parse coordinate reference system: '", wkt.substr(0, 80), "'"));
  }
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return srs;
}

}  // namespace

struct CrsTransform::Impl {
  OGRSpatialReference source;
  OGRSpatialReference target;
  OGRCoordinateTransformation* transform = nullptr;
  ~Impl() { OGRCoordinateTransformation::DestroyCT(transform); }
};

CrsTransform::CrsTransform(const std::string& source_wkt, const std::string& target_wkt)
    : impl_(std::make_unique<Impl>()) {
  impl_->source = ParseSrs(source_wkt);
  impl_->target = ParseSrs(target_wkt);
  impl_->transform = OGRCreateCoordinateTransformation(&impl_->source, &impl_->target);
  if (impl_->transform == nullptr) {
    throw InputError("no coordinate transformation between the two reference systems");
  }
}

CrsTransform::~CrsTransform() = default;

void CrsTransform::Transform(double* x, double* y) const {
  if (!impl_->transform->Transform(1, x, y)) {
    throw InputError(StrCat("coordinate transformation failed at (", *x, ", ", *y, ")"));
  }
}

std::string Wgs84Wkt() { return WktFromEpsg(4326); }

std::string WktFromEpsg(int epsg) {
  OGRSpatialReference srs;
  if (srs.importFromEPSG(epsg) != OGRERR_NONE) {
    throw InputError(StrCat("unknown EPSG code ", epsg));
  }
  char* wkt = nullptr;
  srs.exportToWkt(&wkt);
  std::string result = wkt ? wkt : "";
  CPLFree(wkt);
  return result;
}

bool GeoRef::IsGeographic() const {
  if (!valid) return false;
  OGRSpatialReference srs;
  if (srs.SetFromUserInput(crs_wkt.c_str()) != OGRERR_NONE) return false;
  return srs.IsGeographic() != 0;
}

GeoRef GeoRef::FromEpsg(int epsg, double origin_x, double origin_y, double pixel_size) {
  GeoRef ref;
  ref.valid = true;
  ref.crs_wkt = WktFromEpsg(epsg);
  ref.map_from_pixel.gt = {origin_x, pixel_size, 0.0, origin_y, 0.0, -pixel_size};
  return ref;
}

double GeoRef::GsdMetres(int width_px, int height_px) const {
  if (!valid) throw InputError("the raster is not georeferenced: its pixel size is unknown");
  // Geodesic lengths of one pixel step along x and y at the raster centre, in
  // the CRS's geographic coordinates. The mean of steps over 16 pixels keeps
  // float-precision CRSs (degrees) accurate.
  const double cx = 0.5 * width_px;
  const double cy = 0.5 * height_px;
  constexpr double kStep = 16.0;
  double x[3], y[3];
  map_from_pixel.MapFromPixel(cx, cy, &x[0], &y[0]);
  map_from_pixel.MapFromPixel(cx + kStep, cy, &x[1], &y[1]);
  map_from_pixel.MapFromPixel(cx, cy + kStep, &x[2], &y[2]);
  CrsTransform to_wgs84(crs_wkt, Wgs84Wkt());
  for (int i = 0; i < 3; ++i) to_wgs84.Transform(&x[i], &y[i]);
  const GeographicLib::Geodesic& geod = GeographicLib::Geodesic::WGS84();
  double sx = 0.0, sy = 0.0;
  geod.Inverse(y[0], x[0], y[1], x[1], sx);
  geod.Inverse(y[0], x[0], y[2], x[2], sy);
  // Area of the pixel parallelogram relative to its edge lengths (rotation and
  // shear of the transform).
  const auto& g = map_from_pixel.gt;
  const double ex = std::hypot(g[1], g[4]);
  const double ey = std::hypot(g[2], g[5]);
  const double sin_angle = std::abs(g[1] * g[5] - g[2] * g[4]) / (ex * ey);
  return std::sqrt((sx / kStep) * (sy / kStep) * sin_angle);
}

GeoRef GeoRef::OfWindow(int col, int row) const {
  GeoRef shifted = *this;
  auto& gt = shifted.map_from_pixel.gt;
  map_from_pixel.MapFromPixel(col, row, &gt[0], &gt[3]);
  return shifted;
}

}  // namespace survey::raster

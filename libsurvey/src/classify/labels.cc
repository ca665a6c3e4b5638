#include "survey/classify/labels.h"

#include <gdal_priv.h>
#include <ogrsf_frmts.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "survey/classify/classes.h"
#include "survey/raster/vector.h"
#include "survey/util/error.h"

namespace survey::classify {
namespace {

using Ring = std::vector<cv::Point>;

// Fixed-point shift for sub-pixel drawing with OpenCV.
constexpr int kShift = 4;
constexpr double kScale = 1 << kShift;

// Fills the pixels whose centres lie inside the rings (even-odd rule, so
// holes stay empty), as GDAL's rasteriser does. Ring vertices are in GDAL
// pixel coordinates (pixel (i, j) covers [i, i+1) x [j, j+1)).
void FillByPixelCentres(const std::vector<std::vector<cv::Point2d>>& rings, cv::Mat* mask) {
  std::vector<double> xs;
  for (int j = 0; j < mask->rows; ++j) {
    const double yc = j + 0.5;
    xs.clear();
    for (const auto& ring : rings) {
      const size_t n = ring.size();
      for (size_t k = 0; k < n; ++k) {
        const cv::Point2d& a = ring[k];
        const cv::Point2d& b = ring[(k + 1) % n];
        if ((a.y <= yc && yc < b.y) || (b.y <= yc && yc < a.y)) {
          xs.push_back(a.x + (yc - a.y) * (b.x - a.x) / (b.y - a.y));
        }
      }
    }
    std::sort(xs.begin(), xs.end());
    uint8_t* row = mask->ptr<uint8_t>(j);
    for (size_t k = 0; k + 1 < xs.size(); k += 2) {
      // Centres i + 0.5 in [x0, x1).
      const int first = std::max(0, static_cast<int>(std::ceil(xs[k] - 0.5)));
      const int last = std::min(mask->cols, static_cast<int>(std::ceil(xs[k + 1] - 0.5)));
      for (int i = first; i < last; ++i) row[i] = 255;
    }
  }
}

struct Painter {
  const raster::GeoRef& georef;
  std::unique_ptr<raster::CrsTransform> to_image;

  cv::Point2d ToGdalPixel(double x, double y) const {
    if (to_image) to_image->Transform(&x, &y);
    double px = 0.0, py = 0.0;
    georef.map_from_pixel.PixelFromMap(x, y, &px, &py);
    return {px, py};
  }
  std::vector<cv::Point2d> ToGdalRing(const OGRSimpleCurve* curve) const {
    std::vector<cv::Point2d> ring;
    for (int i = 0; i < curve->getNumPoints(); ++i) {
      ring.push_back(ToGdalPixel(curve->getX(i), curve->getY(i)));
    }
    return ring;
  }

  cv::Point ToPixel(double x, double y) const {
    if (to_image) to_image->Transform(&x, &y);
    double px = 0.0, py = 0.0;
    georef.map_from_pixel.PixelFromMap(x, y, &px, &py);
    // Pixel centres are at +0.5; OpenCV draws at integer centres.
    return {static_cast<int>(std::lround((px - 0.5) * kScale)),
            static_cast<int>(std::lround((py - 0.5) * kScale))};
  }
  Ring ToRing(const OGRSimpleCurve* curve) const {
    Ring ring;
    for (int i = 0; i < curve->getNumPoints(); ++i) {
      ring.push_back(ToPixel(curve->getX(i), curve->getY(i)));
    }
    return ring;
  }
};

void Paint(const OGRGeometry* g, const Painter& painter, int thickness_px, cv::Mat* mask) {
  const auto type = wkbFlatten(g->getGeometryType());
  switch (type) {
    case wkbLineString: {
      Ring ring = painter.ToRing(g->toLineString());
      if (ring.size() >= 2) {
        cv::polylines(*mask,
                      std::vector<Ring>{ring},
                      false,
                      cv::Scalar(255),
                      thickness_px,
                      cv::LINE_8,
                      kShift);
      }
      break;
    }
    case wkbPolygon: {
      const OGRPolygon* poly = g->toPolygon();
      if (poly->getExteriorRing() == nullptr) break;
      std::vector<std::vector<cv::Point2d>> rings{painter.ToGdalRing(poly->getExteriorRing())};
      for (int i = 0; i < poly->getNumInteriorRings(); ++i) {
        rings.push_back(painter.ToGdalRing(poly->getInteriorRing(i)));
      }
      FillByPixelCentres(rings, mask);
      break;
    }
    case wkbMultiLineString:
    case wkbMultiPolygon:
    case wkbGeometryCollection: {
      const OGRGeometryCollection* coll = g->toGeometryCollection();
      for (int i = 0; i < coll->getNumGeometries(); ++i) {
        Paint(coll->getGeometryRef(i), painter, thickness_px, mask);
      }
      break;
    }
    case wkbPoint:
    case wkbMultiPoint:
      throw InputError("point features cannot be training labels (use lines or polygons)");
    default:
      throw InputError(StrCat("unsupported label geometry type ", OGRGeometryTypeToName(type)));
  }
}

bool IsLine(const OGRGeometry* g) {
  const auto t = wkbFlatten(g->getGeometryType());
  return t == wkbLineString || t == wkbMultiLineString;
}

}  // namespace

void VectorLabelOptions::Check() const {
  if (!(line_width_m > 0.0 && line_width_m <= 100.0)) {
    throw OptionError(StrCat("line width must be in (0, 100] m, got ", line_width_m));
  }
}

cv::Mat RasterizeVectorLabels(const std::string& path,
                              const raster::GeoRef& georef,
                              cv::Size size,
                              double gsd_m,
                              const VectorLabelOptions& options,
                              int* feature_count) {
  options.Check();
  if (!georef.valid) {
    throw InputError("vector labels need a georeferenced image (no geotransform or CRS)");
  }
  SURVEY_CHECK(gsd_m > 0.0);
  const raster::VectorDataset ds = raster::OpenVectorFile(path);

  std::array<cv::Mat, kNumClasses> masks;
  for (auto& m : masks) m = cv::Mat::zeros(size, CV_8UC1);
  int count = 0;
  for (OGRLayer* layer : ds->GetLayers()) {
    Painter painter{georef, raster::TransformFromLayer(*layer, georef.crs_wkt)};
    layer->ResetReading();
    const int class_field = layer->GetLayerDefn()->GetFieldIndex("class");
    const int width_field = layer->GetLayerDefn()->GetFieldIndex("width_m");
    for (auto& feature : *layer) {
      const OGRGeometry* g = feature->GetGeometryRef();
      if (g == nullptr || g->IsEmpty()) continue;
      ClassCode cls = kRoad;
      if (class_field >= 0 && feature->IsFieldSetAndNotNull(class_field)) {
        try {
          cls = ClassFromName(feature->GetFieldAsString(class_field));
        } catch (const InputError& e) {
          throw InputError(StrCat(path, ": feature ", feature->GetFID(), ": ", e.what()));
        }
      } else if (!IsLine(g)) {
        throw InputError(StrCat(
            path, ": feature ", feature->GetFID(), " is not a line and has no 'class' property"));
      }
      double width_m = options.line_width_m;
      if (width_field >= 0 && feature->IsFieldSetAndNotNull(width_field)) {
        width_m = feature->GetFieldAsDouble(width_field);
        if (!(width_m > 0.0 && width_m <= 100.0)) {
          throw InputError(StrCat(path,
                                  ": feature ",
                                  feature->GetFID(),
                                  ": width_m ",
                                  width_m,
                                  " is not in (0, 100] m"));
        }
      }
      const int thickness = std::max(1, static_cast<int>(std::lround(width_m / gsd_m)));
      try {
        Paint(g, painter, thickness, &masks[cls - 1]);
      } catch (const InputError& e) {
        throw InputError(StrCat(path, ": feature ", feature->GetFID(), ": ", e.what()));
      }
      ++count;
    }
  }
  if (feature_count) *feature_count = count;
  cv::Mat labels = cv::Mat::zeros(size, CV_8UC1);
  for (ClassCode c : {kBackground, kGreenery, kWater, kRoad}) labels.setTo(c, masks[c - 1]);
  if (options.background_beyond_m > 0.0) {
    cv::Mat unlabelled = labels == 0;
    cv::Mat dist;
    cv::distanceTransform(unlabelled, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    labels.setTo(kBackground, dist > options.background_beyond_m / gsd_m);
  }
  return labels;
}

}  // namespace survey::classify

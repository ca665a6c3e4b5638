#include "survey/diff/raster_registration.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "survey/raster/georef.h"
#include "survey/raster/raster.h"
#include "survey/util/error.h"

namespace survey::diff {
namespace {

cv::Mat Gray(const raster::Image& image) {
  cv::Mat g;
  if (image.colour.channels() == 3) {
    cv::cvtColor(image.colour, g, cv::COLOR_BGR2GRAY);
  } else {
    g = image.colour;
  }
  g.convertTo(g, CV_32F);
  return g;
}

// Gradient magnitude, zero where `valid` is not (eroded by the kernels).
cv::Mat Gradient(const cv::Mat& gray, const cv::Mat& valid) {
  cv::Mat blurred, gx, gy, mag;
  cv::GaussianBlur(gray, blurred, cv::Size(0, 0), 1.0);
  cv::Sobel(blurred, gx, CV_32F, 1, 0);
  cv::Sobel(blurred, gy, CV_32F, 0, 1);
  cv::magnitude(gx, gy, mag);
  cv::Mat inside;
  cv::erode(valid, inside, cv::Mat::ones(7, 7, CV_8U));
  mag.setTo(0, inside == 0);
  return mag;
}

}  // namespace

ingest::Misregistration EstimateMisregistrationFromRasters(const std::string& older_image,
                                                           const std::string& newer_image,
                                                           const eval::LocalFrame& frame,
                                                           const RasterRegistrationOptions& o) {
  const raster::Image older = raster::ReadImage(older_image);
  const raster::Image newer = raster::ReadImage(newer_image);
  if (!older.georef.valid) throw InputError(StrCat(older_image, ": no georeferencing"));
  if (!newer.georef.valid) throw InputError(StrCat(newer_image, ": no georeferencing"));
  ingest::Misregistration a;
  // The working grid: the older raster's pixels, downsampled by `f`.
  const double f =
      std::max(1.0, static_cast<double>(std::max(older.width(), older.height())) / o.max_size_px);
  const int w = static_cast<int>(older.width() / f), h = static_cast<int>(older.height() / f);
  const raster::CrsTransform older_to_wgs84(older.georef.crs_wkt, raster::Wgs84Wkt());
  const raster::CrsTransform wgs84_to_newer(raster::Wgs84Wkt(), newer.georef.crs_wkt);
  // Working pixel (c, r) -> lon/lat, frame and newer pixel; affine from
  // three corners (well under a pixel over a raster of a few km).
  auto lonlat = [&](double c, double r) {
    double x = 0, y = 0;
    older.georef.map_from_pixel.MapFromPixel(c * f, r * f, &x, &y);
    older_to_wgs84.Transform(&x, &y);
    return cv::Point2d(x, y);
  };
  std::vector<cv::Point2f> src, dst;
  for (const auto& [c, r] : {std::pair<double, double>{0, 0}, {1.0 * w, 0}, {0, 1.0 * h}}) {
    cv::Point2d p = lonlat(c + 0.5, r + 0.5);  // pixel centres (OpenCV indices)
    wgs84_to_newer.Transform(&p.x, &p.y);
    double px = 0, py = 0;
    newer.georef.map_from_pixel.PixelFromMap(p.x, p.y, &px, &py);
    src.emplace_back(static_cast<float>(c), static_cast<float>(r));
    dst.emplace_back(static_cast<float>(px - 0.5), static_cast<float>(py - 0.5));
  }
  const cv::Mat to_newer = cv::getAffineTransform(src, dst);
  cv::Mat older_gray, older_valid;
  cv::resize(Gray(older), older_gray, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::resize(older.valid, older_valid, cv::Size(w, h), 0, 0, cv::INTER_NEAREST);
  cv::Mat newer_gray, newer_valid;
  const int flags = cv::INTER_LINEAR | cv::WARP_INVERSE_MAP;
  cv::warpAffine(Gray(newer), newer_gray, to_newer, cv::Size(w, h), flags);
  cv::warpAffine(
      newer.valid, newer_valid, to_newer, cv::Size(w, h), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP);
  cv::Mat both = (older_valid > 0) & (newer_valid > 0);
  const cv::Mat g_old = Gradient(older_gray, both), g_new = Gradient(newer_gray, both);

  // Metres per working pixel along columns and rows, in the frame.
  const cv::Point2d centre = lonlat(0.5 * w, 0.5 * h), right = lonlat(0.5 * w + 1, 0.5 * h),
                    down = lonlat(0.5 * w, 0.5 * h + 1);
  const eval::Vec2 e0 = frame.EnuFromLonLat(centre.x, centre.y);
  const eval::Vec2 ec = frame.EnuFromLonLat(right.x, right.y) - e0;
  const eval::Vec2 er = frame.EnuFromLonLat(down.x, down.y) - e0;
  auto metres = [&](const cv::Point2d& px) { return ec * px.x + er * px.y; };

  auto correlate = [&](const cv::Rect& roi, double* response) {
    cv::Mat window;
    cv::createHanningWindow(window, roi.size(), CV_32F);
    return cv::phaseCorrelate(g_old(roi), g_new(roi), window, response);
  };
  double response = 0.0;
  const cv::Point2d whole = correlate(cv::Rect(0, 0, w, h), &response);
  const eval::Vec2 d = metres(whole);  // newer content sits at older + d
  std::vector<eval::Vec2> parts;
  for (int qy = 0; qy < 2; ++qy) {
    for (int qx = 0; qx < 2; ++qx) {
      double r = 0.0;
      const cv::Rect roi(qx * w / 2, qy * h / 2, w / 2, h / 2);
      parts.push_back(metres(correlate(roi, &r)));
    }
  }
  double worst = 0.0;
  eval::Vec2 mean(0, 0);
  for (const auto& p : parts) worst = std::max(worst, (p - d).norm()), mean += p / 4.0;
  double var_e = 0.0, var_n = 0.0, cov = 0.0;
  for (const auto& p : parts) {
    var_e += (p.x() - mean.x()) * (p.x() - mean.x()) / 3.0;
    var_n += (p.y() - mean.y()) * (p.y() - mean.y()) / 3.0;
    cov += (p.x() - mean.x()) * (p.y() - mean.y()) / 3.0;
  }
  const double floor_m2 = std::pow(0.25 * ec.norm(), 2);
  const double sigma_e = std::sqrt(std::max(var_e / 4.0, floor_m2)),
               sigma_n = std::sqrt(std::max(var_n / 4.0, floor_m2));
  const std::string figures = StrCat("phase correlation of the gradient images: shift (",
                                     std::lround(d.x() * 100) / 100.0,
                                     ", ",
                                     std::lround(d.y() * 100) / 100.0,
                                     ") m, response ",
                                     std::lround(response * 1000) / 1000.0,
                                     ", quadrants within ",
                                     std::lround(worst * 100) / 100.0,
                                     " m of it, sigma (",
                                     std::lround(sigma_e * 100) / 100.0,
                                     ", ",
                                     std::lround(sigma_n * 100) / 100.0,
                                     ") m");
  if (response < o.min_response || d.norm() > o.max_shift_m ||
      std::max(sigma_e, sigma_n) > o.max_sigma_m) {
    a.note = StrCat("rasters refused: ", figures);
    return a;
  }
  a.method = "rasters";
  a.centre_m = {e0.x(), e0.y()};
  a.offset_m = {-d.x(), -d.y()};
  a.pairs = 4;
  a.offset_cov_m2[0] = sigma_e * sigma_e;
  a.offset_cov_m2[1] = cov / 4.0;
  a.offset_cov_m2[2] = sigma_n * sigma_n;
  a.offset_sigma_m = std::sqrt(0.5 * (a.offset_cov_m2[0] + a.offset_cov_m2[2]));
  a.sigma_m = std::sqrt(0.5 * (var_e + var_n));
  a.rms_m = a.sigma_m;
  a.note = figures;
  return a;
}

}  // namespace survey::diff

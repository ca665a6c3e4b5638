#include "survey/raster/window.h"

#include <algorithm>
#include <cstdint>

#include "survey/util/error.h"

namespace survey::raster {

cv::Rect WindowFromValues(const std::vector<int>& values) {
  if (values.empty()) return cv::Rect();
  if (values.size() != 4 || values[2] <= 0 || values[3] <= 0 || values[0] < 0 || values[1] < 0) {
    throw OptionError(
        "--window takes COL,ROW,WIDTH,HEIGHT with COL, ROW >= 0 and positive WIDTH, HEIGHT");
  }
  return cv::Rect(values[0], values[1], values[2], values[3]);
}

cv::Rect ClipWindow(const cv::Rect& window, const cv::Size& size, const std::string& raster_name) {
  if (window.empty()) return cv::Rect(cv::Point(0, 0), size);
  const int64_t x0 = std::max(0, window.x), y0 = std::max(0, window.y);
  const int64_t x1 = std::min<int64_t>(size.width, int64_t{window.x} + window.width);
  const int64_t y1 = std::min<int64_t>(size.height, int64_t{window.y} + window.height);
  if (x1 <= x0 || y1 <= y0) {
    throw OptionError(StrCat(
        "--window lies outside the ", size.width, "x", size.height, " raster ", raster_name));
  }
  return cv::Rect(static_cast<int>(x0),
                  static_cast<int>(y0),
                  static_cast<int>(x1 - x0),
                  static_cast<int>(y1 - y0));
}

void CheckPlausibleGsd(double gsd_m, const std::string& path) {
  if (!(gsd_m >= 0.05 && gsd_m <= 100.0)) {
    throw InputError(StrCat(path,
                            ": implausible ground sampling distance ",
                            gsd_m,
                            " m per pixel (survey handles 0.05-100 m)"));
  }
}

}  // namespace survey::raster

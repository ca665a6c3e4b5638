#include <algorithm>
#include <cstdint>
#include <filesystem>

#include "survey/util/error.h"

#include "commands.h"

namespace survey::tools {

raster::Image ReadInputImage(const std::string& path,
                             const std::vector<int>& window,
                             double gsd_override_m,
                             cv::Rect* read_window) {
  raster::RasterReader reader(path);
  const auto& info = reader.info();
  if (gsd_override_m < 0.0)
    throw OptionError(StrCat("--gsd must be positive, got ", gsd_override_m));
  cv::Rect rect(0, 0, info.width, info.height);
  if (!window.empty()) {
    if (window.size() != 4 || window[2] <= 0 || window[3] <= 0 || window[0] < 0 || window[1] < 0) {
      throw OptionError(
          "--window takes COL,ROW,WIDTH,HEIGHT with COL, ROW >= 0 and positive WIDTH, HEIGHT");
    }
    // Clip in 64 bits: COL + WIDTH may not fit an int.
    const int64_t x1 = std::min<int64_t>(info.width, int64_t{window[0]} + window[2]);
    const int64_t y1 = std::min<int64_t>(info.height, int64_t{window[1]} + window[3]);
    rect = window[0] < info.width && window[1] < info.height
               ? cv::Rect(window[0],
                          window[1],
                          static_cast<int>(x1 - window[0]),
                          static_cast<int>(y1 - window[1]))
               : cv::Rect();
    if (rect.area() == 0) {
      throw OptionError(
          StrCat("--window lies outside the ", info.width, "x", info.height, " raster ", path));
    }
  }
  raster::Image image = reader.Read(rect);
  if (gsd_override_m > 0.0) image.gsd_m = gsd_override_m;
  if (!(image.gsd_m > 0.0)) {
    throw InputError(StrCat(path, ": not georeferenced, so its pixel size is unknown: pass --gsd"));
  }
  if (image.gsd_m < 0.05 || image.gsd_m > 100.0) {
    throw InputError(StrCat(path,
                            ": implausible ground sampling distance ",
                            image.gsd_m,
                            " m per pixel (survey handles 0.05-100 m)"));
  }
  if (read_window) *read_window = rect;
  return image;
}

}  // namespace survey::tools

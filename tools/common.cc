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
  cv::Rect rect(0, 0, info.width, info.height);
  if (!window.empty()) {
    if (window.size() != 4 || window[2] <= 0 || window[3] <= 0) {
      throw OptionError("--window takes COL,ROW,WIDTH,HEIGHT with positive WIDTH and HEIGHT");
    }
    rect = cv::Rect(window[0], window[1], window[2], window[3]) & rect;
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

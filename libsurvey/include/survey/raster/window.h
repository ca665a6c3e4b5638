// The checks every reader of a survey raster applies before it reads: the
// pixel window it was asked for (`--window COL,ROW,WIDTH,HEIGHT`, as
// gdal_translate -srcwin) clipped to the raster, and a plausible ground
// sampling distance. `survey ingest` and the single-image verbs share them.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace survey::raster {

// The window of --window values COL,ROW,WIDTH,HEIGHT; no values: an empty
// rect (the whole raster). Throws OptionError naming --window unless there
// are four with COL, ROW >= 0 and WIDTH, HEIGHT > 0.
cv::Rect WindowFromValues(const std::vector<int>& values);

// `window` clipped to a raster of `size`, in 64-bit arithmetic (COL + WIDTH
// may not fit an int); an empty window is the whole raster. Throws
// OptionError naming --window when it lies outside the raster (named
// `raster_name` in the message).
cv::Rect ClipWindow(const cv::Rect& window, const cv::Size& size, const std::string& raster_name);

// Throws InputError naming `path` unless 0.05 <= gsd_m <= 100 metres per
// pixel, the range survey handles.
void CheckPlausibleGsd(double gsd_m, const std::string& path);

}  // namespace survey::raster

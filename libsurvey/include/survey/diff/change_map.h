// The change map of a diff: a PNG-ready BGR image in the older survey's frame
// (north up), the two networks (older grey, newer light blue, aligned by the
// misregistration), or with rasters given the imagery (the older and newer
// images blended, or side by side), and the changes drawn over them: added
// green, removed red, changed orange, not observed purple (unchanged
// intersections as small grey dots), with a legend.
#pragma once

#include <opencv2/core.hpp>

#include <string>

#include "survey/diff/diff.h"

namespace survey::diff {

struct ChangeMapOptions {
  int max_size_px = 1600;  // the longer side of one panel, [200, 8000]
  std::string from_image;  // optional rasters of the two surveys
  std::string to_image;
  bool side_by_side = false;  // with both images: two panels instead of a blend
  void Check() const;         // throws OptionError
};

// Throws InputError for an unreadable raster.
cv::Mat DrawChangeMap(const DiffResult& result,
                      const SurveyData& from,
                      const SurveyData& to,
                      const ChangeMapOptions& options);

}  // namespace survey::diff

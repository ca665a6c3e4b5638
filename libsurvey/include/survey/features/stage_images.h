// The extraction's stage images (survey extract --debug-dir): the paper's
// Fig. 8 (a segmentation, b road components over the image, c skeleton,
// d network with centrelines and intersections), its Fig. 5 (e joining search
// regions and bridges) and Fig. 6 (f spline centrelines and their nodes).
// Drawn at the working resolution the stage rasters are at (ExtractResult).
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "survey/features/extract.h"
#include "survey/raster/raster.h"

namespace survey::features {

struct StageImage {
  std::string name;  // file name, e.g. "a_segmentation.png"
  cv::Mat image;     // CV_8UC3 BGR, or CV_8UC1 for the skeleton
};

// The six images, a to f in order, of `result` extracted from `image` (the
// input, at its own resolution: it is reduced here to the working one).
// Colours in (b): kept road components yellow, rejected compact ones magenta,
// too small grey, blobs cut as too wide orange, glare moved to water cyan.
std::vector<StageImage> RenderStageImages(const raster::Image& image, const ExtractResult& result);

// RenderStageImages written as PNG into the folder `dir` (which must exist).
// Throws OutputError as raster::WritePng does.
void WriteStageImages(const std::string& dir,
                      const raster::Image& image,
                      const ExtractResult& result);

}  // namespace survey::features

// Block reduction of an image by an integer factor: the working resolution
// of the extraction core (features/extract.h).
#pragma once

#include "survey/raster/raster.h"

namespace survey::raster {

// Each output pixel is the mean of one `factor` x `factor` block of the input
// (the last row and column of blocks padded by replicating the border), and
// valid only when every input pixel of its block is. The georeference
// describes the reduced grid (same top-left corner, pixels `factor` times
// larger); gsd_m is multiplied by `factor`. factor == 1 returns a copy that
// shares the pixel buffers. Throws CheckError for factor < 1.
Image ReduceImage(const Image& image, int factor);

// Pixel-centre coordinates (integers at pixel centres) of the reduced grid
// back in the input's: (p + 0.5) * factor - 0.5.
inline cv::Point2d FullFromReduced(const cv::Point2d& p, int factor) {
  return (p + cv::Point2d(0.5, 0.5)) * factor - cv::Point2d(0.5, 0.5);
}

}  // namespace survey::raster

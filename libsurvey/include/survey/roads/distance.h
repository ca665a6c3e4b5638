// Distance to the background, as the extractor reads road widths from it.
//
// OpenCV's 3x3 chamfer distance (cv::distanceTransform with DIST_L2 and
// DIST_MASK_3): two raster passes, forward over the N, NE, NW and W
// neighbours and backward over S, SE, SW and E, with steps of 0.955 along
// rows and columns and 1.3693 diagonally in 16.16 fixed point. The same
// recurrences here give the same floats, but runs of background pixels are
// filled rather than visited (most of a frame is not road) and the work
// buffer is kept per thread (a fresh 1024x768 one is 3 MB of page faults).
#pragma once

#include <opencv2/core.hpp>

namespace survey::roads {

// `mask`: CV_8UC1, non-zero = foreground. `distance` (reused if already
// CV_32FC1 of the size): CV_32FC1, each foreground pixel's chamfer distance in
// pixels to the nearest zero pixel (the frame's border is not background;
// without any background, 8192), 0 on the background. Equal to
// cv::distanceTransform(mask, distance, cv::DIST_L2, cv::DIST_MASK_3) bit for
// bit. Thread-safe.
void ChamferDistance(const cv::Mat& mask, cv::Mat* distance);

}  // namespace survey::roads

// Morphology of binary masks, 64 pixels to a machine word.
//
// The road filter dilates, erodes, closes and opens 0/255 masks with discs
// up to 25 pixels across, several times faster here than cv::morphologyEx
// (BENCHMARKS.md). A structuring element whose rows
// are intervals centred on its centre column (cv::MORPH_ELLIPSE,
// cv::MORPH_RECT, cv::MORPH_CROSS, odd sizes) is an OR (dilation) or an AND
// (erosion) over its rows of the mask's rows shifted by the row's offset and
// spread horizontally by the row's half-width: each spread is a few shifts
// of a row of words. For every mask and such element the result equals
// cv::dilate / cv::erode / cv::morphologyEx with the default anchor, one
// iteration and the default border (outside the image nothing is road to a
// dilation and everything is to an erosion).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace survey::roads {

// `mask`: CV_8UC1, non-zero = set. `op`: cv::MORPH_DILATE, MORPH_ERODE,
// MORPH_CLOSE or MORPH_OPEN. `kernel`: CV_8UC1 of odd width and height.
// `out` (may be `mask`) is CV_8UC1, 255 = set, 0 elsewhere: the OpenCV
// result when `mask` is 0/255. Elements of another shape, and those under 7
// pixels across (where OpenCV is faster), go to cv::morphologyEx. Thread-safe
// (scratch buffers are per thread).
void MorphologyBinary(const cv::Mat& mask, cv::MorphTypes op, const cv::Mat& kernel, cv::Mat* out);

}  // namespace survey::roads

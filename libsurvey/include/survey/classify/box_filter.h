// The normalised box filter of the texture features' smoothing, bit for bit
// cv::boxFilter(src, dst, CV_32F, cv::Size(k, k), cv::Point(-1, -1), true,
// cv::BORDER_REFLECT) on CV_32FC1: OpenCV sums each row's k pixels in double
// (five or three terms written out for k = 5, 3; a running sum otherwise),
// keeps a running double sum of k row sums down each column, and scales by
// 1 / k^2. The same operations here, four (AVX-512: eight) columns at a time
// and with the row and column passes fused, which is faster (BENCHMARKS.md).
#pragma once

#include <opencv2/core.hpp>

namespace survey::classify {

// `src`: CV_32FC1, non-empty; `ksize` odd, >= 3; `dst` (not `src`; reused if
// already CV_32FC1 of the size) gets the filtered image. Sizes smaller than
// the kernel go to cv::boxFilter. Thread-safe (scratch is per thread).
void BoxFilterReflect(const cv::Mat& src, int ksize, cv::Mat* dst);

}  // namespace survey::classify

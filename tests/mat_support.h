// Comparisons of images for the tests.
#pragma once

#include <opencv2/core.hpp>

#include <cstring>

namespace survey::testing {

// Whether a and b have the same size and type and the same bytes (floats
// compared bit for bit, not by value).
inline bool BitIdentical(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y) {
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

}  // namespace survey::testing

// Random road-like masks for the roads tests.
#pragma once

#include <opencv2/imgproc.hpp>

#include <cstdint>

namespace survey::roads::testing {

// 400 x 300: a dozen thick random lines (whose crossings enclose holes), a
// disc, and a bar along the left border.
inline cv::Mat RandomRoadMask(uint64_t seed) {
  cv::Mat m(300, 400, CV_8UC1, cv::Scalar(0));
  cv::RNG rng(seed);
  for (int i = 0; i < 12; ++i) {
    cv::Point a(rng.uniform(0, 400), rng.uniform(0, 300));
    cv::Point b(rng.uniform(0, 400), rng.uniform(0, 300));
    cv::line(m, a, b, cv::Scalar(255), rng.uniform(3, 25));
  }
  cv::circle(m, {200, 150}, 40, cv::Scalar(255), -1);
  cv::rectangle(m, {0, 0}, {30, 299}, cv::Scalar(255), -1);  // touches the border
  return m;
}

}  // namespace survey::roads::testing

#include "noise.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace survey::sim::internal {

cv::Mat1f NoiseField(cv::RNG& rng, cv::Size size, double scale_px) {
  cv::Mat1f field;
  constexpr double kDirectMax = 3.0;
  if (scale_px <= kDirectMax) {
    field.create(size);
    rng.fill(field, cv::RNG::NORMAL, 0.0, 1.0);
    if (scale_px >= 0.3)
      cv::GaussianBlur(field, field, cv::Size(), scale_px, scale_px, cv::BORDER_REFLECT);
  } else {
    // Blur with sigma 1.5 at 1/factor resolution, then interpolate up.
    const double factor = scale_px / 1.5;
    const cv::Size small(std::max(4, static_cast<int>(std::ceil(size.width / factor)) + 2),
                         std::max(4, static_cast<int>(std::ceil(size.height / factor)) + 2));
    cv::Mat1f coarse(small);
    rng.fill(coarse, cv::RNG::NORMAL, 0.0, 1.0);
    cv::GaussianBlur(coarse, coarse, cv::Size(), 1.5, 1.5, cv::BORDER_REFLECT);
    cv::resize(coarse, field, size, 0.0, 0.0, cv::INTER_CUBIC);
  }
  cv::Scalar mean, stddev;
  cv::meanStdDev(field, mean, stddev);
  const double sd = stddev[0] > 1e-12 ? stddev[0] : 1.0;
  field.convertTo(field, CV_32F, 1.0 / sd, -mean[0] / sd);
  return field;
}

}  // namespace survey::sim::internal

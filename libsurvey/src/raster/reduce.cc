#include "survey/raster/reduce.h"

#include <opencv2/imgproc.hpp>

#include "survey/util/error.h"

namespace survey::raster {
namespace {

// Mean of factor x factor blocks, the input padded to whole blocks.
cv::Mat BlockMean(const cv::Mat& in, int factor) {
  cv::Mat padded;
  cv::copyMakeBorder(in,
                     padded,
                     0,
                     (factor - in.rows % factor) % factor,
                     0,
                     (factor - in.cols % factor) % factor,
                     cv::BORDER_REPLICATE);
  cv::Mat out;
  cv::resize(
      padded, out, cv::Size(padded.cols / factor, padded.rows / factor), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace

Image ReduceImage(const Image& image, int factor) {
  SURVEY_CHECK(factor >= 1) << "reduction factor " << factor;
  if (factor == 1) return image;
  Image out;
  out.layout = image.layout;
  out.colour = BlockMean(image.colour, factor);
  if (!image.nir.empty()) out.nir = BlockMean(image.nir, factor);
  // Valid only if the whole block is: the block mean of 0/255 is 255 then.
  cv::threshold(BlockMean(image.valid, factor), out.valid, 254, 255, cv::THRESH_BINARY);
  out.georef = image.georef;
  for (int i : {1, 2, 4, 5}) out.georef.map_from_pixel.gt[i] *= factor;
  out.gsd_m = image.gsd_m * factor;
  return out;
}

}  // namespace survey::raster

// Block reduction (the extraction core's working resolution).
#include "survey/raster/reduce.h"

#include <gtest/gtest.h>

namespace survey::raster {
namespace {

TEST(Reduce, BlockMeansValidityAndGeoreference) {
  Image in;
  in.colour = cv::Mat(3, 5, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 5; ++x) in.colour.at<cv::Vec3b>(y, x) = cv::Vec3b(10 * x, 20 * y, 7);
  }
  in.valid = cv::Mat(3, 5, CV_8UC1, cv::Scalar(255));
  in.valid.at<uint8_t>(0, 3) = 0;
  in.georef = GeoRef::FromEpsg(32615, 1000.0, 2000.0, 0.5);
  in.gsd_m = 0.5;
  const Image out = ReduceImage(in, 2);
  ASSERT_EQ(out.colour.size(), cv::Size(3, 2));  // padded to whole blocks
  // Block (0,0): x 0..1, y 0..1 -> blue mean 5, green mean 10.
  EXPECT_EQ(out.colour.at<cv::Vec3b>(0, 0), cv::Vec3b(5, 10, 7));
  // The last column's blocks replicate column 4.
  EXPECT_EQ(out.colour.at<cv::Vec3b>(0, 2)[0], 40);
  EXPECT_EQ(out.valid.at<uint8_t>(0, 1), 0);  // holds the invalid (3, 0)
  EXPECT_EQ(out.valid.at<uint8_t>(0, 0), 255);
  EXPECT_DOUBLE_EQ(out.gsd_m, 1.0);
  double x, y;
  out.georef.map_from_pixel.MapFromPixel(1.0, 1.0, &x, &y);
  EXPECT_DOUBLE_EQ(x, 1001.0);
  EXPECT_DOUBLE_EQ(y, 1999.0);
  // Pixel centres: reduced pixel 0 covers input pixels 0 and 1 (centre 0.5).
  EXPECT_DOUBLE_EQ(FullFromReduced({0.0, 1.0}, 2).x, 0.5);
  EXPECT_DOUBLE_EQ(FullFromReduced({0.0, 1.0}, 2).y, 2.5);
  // Factor 1 is the image itself.
  EXPECT_EQ(ReduceImage(in, 1).colour.data, in.colour.data);
}

}  // namespace
}  // namespace survey::raster

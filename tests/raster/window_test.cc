// The window and GSD checks shared by `survey ingest` and the image verbs.
#include "survey/raster/window.h"

#include <gtest/gtest.h>

#include <climits>
#include <cmath>

#include "survey/raster/georef.h"
#include "survey/util/error.h"

namespace survey::raster {
namespace {

TEST(Window, FromValues) {
  EXPECT_EQ(WindowFromValues({}), cv::Rect());
  EXPECT_EQ(WindowFromValues({1, 2, 3, 4}), cv::Rect(1, 2, 3, 4));
  EXPECT_THROW(WindowFromValues({1, 2, 3}), OptionError);
  EXPECT_THROW(WindowFromValues({-1, 2, 3, 4}), OptionError);
  EXPECT_THROW(WindowFromValues({1, 2, 0, 4}), OptionError);
}

TEST(Window, ClippedToTheRaster) {
  const cv::Size size(100, 50);
  EXPECT_EQ(ClipWindow(cv::Rect(), size, "a.tif"), cv::Rect(0, 0, 100, 50));
  EXPECT_EQ(ClipWindow(cv::Rect(10, 20, 30, 10), size, "a.tif"), cv::Rect(10, 20, 30, 10));
  EXPECT_EQ(ClipWindow(cv::Rect(90, 40, 30, 30), size, "a.tif"), cv::Rect(90, 40, 10, 10));
  // COL + WIDTH past INT_MAX is clipped, not wrapped.
  EXPECT_EQ(ClipWindow(cv::Rect(90, 0, INT_MAX, INT_MAX), size, "a.tif"), cv::Rect(90, 0, 10, 50));
  try {
    ClipWindow(cv::Rect(100, 0, 5, 5), size, "a.tif");
    FAIL() << "no throw";
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "--window lies outside the 100x50 raster a.tif");
  }
}

TEST(Window, PlausibleGsd) {
  EXPECT_NO_THROW(CheckPlausibleGsd(0.05, "a.tif"));
  EXPECT_NO_THROW(CheckPlausibleGsd(100.0, "a.tif"));
  EXPECT_THROW(CheckPlausibleGsd(0.049, "a.tif"), InputError);
  EXPECT_THROW(CheckPlausibleGsd(101.0, "a.tif"), InputError);
  EXPECT_THROW(CheckPlausibleGsd(std::nan(""), "a.tif"), InputError);
}

TEST(Window, GeoRefOfWindow) {
  GeoRef g;
  g.valid = true;
  g.map_from_pixel.gt = {500000.0, 0.5, 0.01, 4100000.0, 0.02, -0.5};  // with rotation terms
  const GeoRef w = g.OfWindow(30, 40);
  // Pixel (px, py) of the window is pixel (30 + px, 40 + py) of the raster.
  for (const cv::Point2d p : {cv::Point2d(0, 0), cv::Point2d(7.5, 3.25)}) {
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    w.map_from_pixel.MapFromPixel(p.x, p.y, &x0, &y0);
    g.map_from_pixel.MapFromPixel(30 + p.x, 40 + p.y, &x1, &y1);
    EXPECT_NEAR(x0, x1, 1e-6);
    EXPECT_NEAR(y0, y1, 1e-6);
  }
}

}  // namespace
}  // namespace survey::raster

// Camera frames rendered from georeferenced imagery for a true pose.
//
// Geometry: flat terrain. A frame pixel's ray (geo::camera.h, OpenCV pixel
// convention) meets the NED ground plane down = ground_down_m; the ground
// point's exact geodetic position (geo::LocalNed) goes to the raster's pixel
// through its georeferencing (any CRS, rotated geotransforms too:
// geo::Georegistration). That chain is evaluated exactly on a grid of frame
// pixels every kGridStepPx and interpolated bilinearly in between (under
// 0.01 raster pixels off for the nadir camera; tests/flight/render_test.cc
// checks known ground points land within 0.5 px). A DEM is not supported
// (the paper's imagery is flat too).
// Radiometry: bilinear sampling of the 8-bit imagery (raster::RasterReader's
// scaling); pixels whose ground point is outside the raster, on its nodata or
// alpha-0 pixels, above the horizon or more than 20 heights away
// horizontally (grazing rays) are nodata (valid 0, colour 0). Then,
// optionally: gain and offset, a Gaussian blur (sigma blur_px), white noise
// (sigma noise_sigma grey levels, seeded per frame: deterministic).
// I/O: each frame reads only the bounding window of its footprint from the
// raster (windowed RasterIO), never the whole raster. Not thread-safe (one
// renderer per thread).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>

#include "survey/flight/plan.h"
#include "survey/geo/camera.h"

namespace survey::flight {

inline constexpr int kGridStepPx = 16;

struct RenderedFrame {
  cv::Mat bgr;      // CV_8UC3, the camera's size
  cv::Mat valid;    // CV_8UC1, 255 valid, 0 nodata
  cv::Rect window;  // the raster window read (empty when none was needed)
  double valid_fraction = 0.0;
};

class FrameRenderer {
 public:
  // Opens `ortho_path` (any GDAL raster with a georeference). `ned` is the
  // navigation frame, `ground_down_m` the NED down of the ground plane.
  // Throws InputError if the raster cannot be opened or is not
  // georeferenced, OptionError if the effects are out of range.
  FrameRenderer(const std::string& ortho_path,
                const geo::LocalNed& ned,
                double ground_down_m,
                const geo::PinholeCamera& camera,
                const FrameEffects& effects = {},
                uint64_t seed = 1);
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;

  // The frame seen from `pose`; `frame_index` seeds its noise. Throws
  // InputError if a window of the raster cannot be read.
  RenderedFrame Render(const geo::CameraPose& pose, int frame_index = 0);

  // The raster pixel (GDAL convention: (0, 0) the top-left corner) of a NED
  // ground point (north, east) on the ground plane.
  cv::Point2d RasterPixelOfGround(const Eigen::Vector2d& ground_ne_m) const;
  cv::Size raster_size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace survey::flight

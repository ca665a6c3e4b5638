// A camera frame to ground features (ground_features.h): the frame is run
// through the one extraction core (features::NetworkExtractor, the same code
// and options as the ingest of the map) and its network is put on the ground
// plane with the predicted camera pose and the camera model (geo/camera.h).
//
// Projection (chosen): the frame is first resampled to a ground grid, so the
// core sees a uniform GSD in metres as on satellite tiles (its thresholds and
// the model's Gabor wavelengths are metric). The grid lies on the plane
// z = ground_down_m; its rows run along the PREDICTED heading (the grid's
// "up" is the nose's horizontal direction) by default, or north-up with
// FrameGridOptions::north_up. Grid pixel -> frame pixel is the homography
// geo::PixelFromGroundHomography composed with the grid's ground_from_pixel,
// applied by cv::warpPerspective (bilinear colour; grid pixels the frame
// does not cover are nodata: the frame's quadrilateral filled when the frame
// is all valid, else its `valid` mask warped, nearest). The grid carries a raster::GeoRef in
// the navigation frame (map x = east, y = north, metres, rotation terms for a
// heading-aligned grid), so the core's positions are NED metres and its
// azimuths are degrees from NED north, both as seen through the predicted
// pose. A heading-aligned grid holds about the frame's pixel count (a north-up
// one up to twice as many at 45 degrees of heading: extraction cost follows).
//
// GSD: FrameGridOptions::gsd_m, or (0, default) the frame's nadir GSD,
// (ground_down_m - camera down) / fx, rounded to 0.05 m and clamped to
// [0.25, 2] m. Grid sizes are rounded up to multiples of 32 pixels so the
// buffers (grid, extractor) are reused from frame to frame and reallocated
// only when the footprint grows past them.
#pragma once

#include <memory>

#include "survey/classify/model.h"
#include "survey/features/extract.h"
#include "survey/geo/camera.h"
#include "survey/nav/ground_features.h"
#include "survey/raster/raster.h"

namespace survey::nav {

struct FrameGridOptions {
  double gsd_m = 0.0;     // 0: the frame's nadir GSD (see above); else [0.1, 5]
  bool north_up = false;  // false: rows along the predicted heading
  // The grid is cut to at most this many times the frame's pixel count
  // (around the nadir point), so an oblique view cannot blow it up.
  double max_pixels_factor = 2.5;
  void Check() const;  // throws OptionError naming the option
};

// Wall time of each onboard step of one frame, milliseconds (Table 3).
struct FrameTimes {
  double projection_ms = 0.0;  // grid set-up and warp
  features::StageTimes extraction;
  double total_ms() const { return projection_ms + extraction.total_ms(); }
};

// Not thread-safe (keeps the extractor's buffers): one per thread.
class FrameFeatureExtractor {
 public:
  // Throws OptionError for bad options or a camera that fails Check(),
  // IncompatibleError for a model of another band layout than the frames'.
  FrameFeatureExtractor(const classify::Model& model,
                        const features::ExtractOptions& options,
                        const geo::PinholeCamera& camera,
                        const FrameGridOptions& grid = {});
  ~FrameFeatureExtractor();

  // `frame` as the camera saw it (OpenCV pixel convention, `valid` marking
  // pixels outside the imagery; empty `valid` = all valid), of the camera's
  // size; `pose` the predicted camera pose and `ground_down_m` the ground
  // plane's NED down coordinate (below the camera). Returns no features when
  // the camera does not look down at the plane. Throws CheckError for a frame
  // of another size, IncompatibleError for another band layout.
  GroundFeatures Extract(const raster::Image& frame,
                         double time_s,
                         const geo::CameraPose& pose,
                         double ground_down_m,
                         FrameTimes* times = nullptr);

  // The last frame's ground grid (colour, valid, georef) and the core's
  // result on it (stage images), for debugging and tests.
  const raster::Image& last_grid() const;
  const features::ExtractResult& last_result() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace survey::nav

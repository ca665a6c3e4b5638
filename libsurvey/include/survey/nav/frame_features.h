// A camera frame to ground features (ground_features.h): the frame is run
// through the one extraction core (features::NetworkExtractor, the same code
// and options as the ingest of the map) and its network is projected to the
// ground plane with the predicted camera pose and the camera model
// (geo/camera.h). How the projection is done (features projected point by
// point, or the frame resampled to a north-up ground grid before extraction
// so that the core sees a uniform GSD as on satellite tiles) is the
// implementation's choice and is documented here once chosen.
#pragma once

#include <memory>

#include "survey/classify/model.h"
#include "survey/features/extract.h"
#include "survey/geo/camera.h"
#include "survey/nav/ground_features.h"
#include "survey/raster/raster.h"

namespace survey::nav {

// Wall time of each onboard step of one frame, milliseconds (Table 3).
struct FrameTimes {
  double projection_ms = 0.0;
  features::StageTimes extraction;
};

// Not thread-safe (keeps the extractor's buffers): one per thread.
class FrameFeatureExtractor {
 public:
  // Throws OptionError for bad options or a camera that fails Check(),
  // IncompatibleError for a model of another band layout than the frames'.
  FrameFeatureExtractor(const classify::Model& model,
                        const features::ExtractOptions& options,
                        const geo::PinholeCamera& camera);
  ~FrameFeatureExtractor();

  // `frame` as the camera saw it (OpenCV pixel convention, `valid` marking
  // pixels outside the imagery), `pose` the predicted camera pose and
  // `ground_down_m` the ground plane's NED down coordinate.
  GroundFeatures Extract(const raster::Image& frame,
                         double time_s,
                         const geo::CameraPose& pose,
                         double ground_down_m,
                         FrameTimes* times = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace survey::nav

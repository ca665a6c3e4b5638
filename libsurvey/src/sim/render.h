// Internal to sim: rasterises one epoch of a scene into an RGB image and a
// label raster from the same geometry.
//
// Pixel frame: px = (x_local + shift_x) / gsd, py = -(y_local + shift_y) / gsd
// with (0, 0) the top-left corner of the top-left pixel; pixel (c, r) has its
// centre at (c + 0.5, r + 0.5). A pixel's label is that of the topmost object
// covering its centre; image edges are anti-aliased by coverage estimated from
// the signed distance to the same outlines, so label and image agree.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "road_network.h"
#include "site_plan.h"

namespace survey::sim::internal {

// Appearance of one epoch ("year"): season, sun and sensor.
struct EpochLook {
  int epoch = 0;
  double dryness = 0.3;            // 0 lush green .. 1 dry brown grass
  double sun_azimuth_deg = 150.0;  // clockwise from north
  double sun_elevation_deg = 50.0;
  double shadow_strength = 0.5;  // fraction of light removed in full shadow
  cv::Vec3d gain{1, 1, 1};       // per channel (R, G, B)
  double contrast = 1.0;         // about mid-grey
  double offset = 0.0;           // added to all channels
  double haze = 0.0;             // blend towards a bluish grey
  double water_shift = 0.0;      // -1..1 colour variation of the lake
  double foliage_shift = 0.0;    // -1..1 lighter/yellower (+) or darker (-)
  double asphalt_shift = 0.0;    // brightness change of old asphalt, levels
  double car_fill = 0.5;         // fraction of parking stalls with a car
  double sensor_noise = 1.8;     // sigma of per-pixel noise, levels
  uint64_t noise_seed = 1;
};

struct EpochRender {
  cv::Mat image;   // CV_8UC3 BGR
  cv::Mat labels;  // CV_8UC1 TruthLabel
};

EpochRender RenderEpoch(const Network& network,
                        const EpochGraph& graph,
                        const SitePlan& plan,
                        const std::vector<Polygon>& glare_m,
                        const SceneOptions& options,
                        const EpochLook& look,
                        double shift_x_m,
                        double shift_y_m);

}  // namespace survey::sim::internal

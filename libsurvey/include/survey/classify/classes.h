// The label codes of survey, one code space for classifier outputs, training
// label rasters and synthetic truth:
//   0 nodata        never classified (alpha 0 / nodata / outside the image)
//   1 road          carriageway
//   2 greenery      grass, trees
//   3 water
//   4 background    everything else (buildings, soil, ...)
//   5 parking       truth only: asphalt that is not a road (trains as road:
//                   it is road material; road filtering rejects it later)
//   6 road-like roof  truth only: ignored in training and evaluation
//   7 glare         truth only: ignored in training and evaluation
//   255 unclassified  classifier output: rejected by the likelihood threshold
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>

namespace survey::classify {

enum ClassCode : uint8_t {
  kNodata = 0,
  kRoad = 1,
  kGreenery = 2,
  kWater = 3,
  kBackground = 4,
  kParkingTruth = 5,
  kRoadLikeRoofTruth = 6,
  kGlareTruth = 7,
  kUnclassified = 255,
};

// The classes the classifier models, in code order 1..4.
constexpr int kNumClasses = 4;
constexpr ClassCode kClasses[kNumClasses] = {kRoad, kGreenery, kWater, kBackground};

// "road", "greenery", "water", "background", "nodata", "unclassified", ...
const char* ClassName(uint8_t code);
// Accepts names and numeric codes 1-4. Throws InputError otherwise.
ClassCode ClassFromName(const std::string& name);

// What a label code means for training and evaluation: one of the four
// classes, or kNodata for "ignore" (nodata, road-like roof, glare, 255).
ClassCode TrainingClassOf(uint8_t code);

// Preview colour (BGR) of a code.
cv::Vec3b ClassColourBgr(uint8_t code);
// RGBA colour table for label GeoTIFFs, 256 entries.
std::array<unsigned char, 4> ClassColourRgba(uint8_t code);

// Colour preview of a label image (CV_8UC1 -> CV_8UC3).
cv::Mat ColourizeLabels(const cv::Mat& labels);
// Labels blended over an image (alpha in [0, 1]); nodata left as is.
cv::Mat OverlayLabels(const cv::Mat& image_bgr, const cv::Mat& labels, double alpha = 0.45);

}  // namespace survey::classify

#include "survey/classify/classes.h"

#include <opencv2/imgproc.hpp>

#include <array>

#include "survey/util/error.h"

namespace survey::classify {

const char* ClassName(uint8_t code) {
  switch (code) {
    case kNodata:
      return "nodata";
    case kRoad:
      return "road";
    case kGreenery:
      return "greenery";
    case kWater:
      return "water";
    case kBackground:
      return "background";
    case kParkingTruth:
      return "parking";
    case kRoadLikeRoofTruth:
      return "road_like_roof";
    case kGlareTruth:
      return "glare";
    case kUnclassified:
      return "unclassified";
    default:
      return "unknown";
  }
}

ClassCode ClassFromName(const std::string& name) {
  for (ClassCode c : kClasses) {
    if (name == ClassName(c) || name == std::to_string(static_cast<int>(c))) return c;
  }
  throw InputError(
      StrCat("unknown class '", name, "' (expected road, greenery, water, background or 1-4)"));
}

ClassCode TrainingClassOf(uint8_t code) {
  switch (code) {
    case kRoad:
    case kParkingTruth:
      return kRoad;
    case kGreenery:
      return kGreenery;
    case kWater:
      return kWater;
    case kBackground:
      return kBackground;
    default:
      return kNodata;
  }
}

std::array<unsigned char, 4> ClassColourRgba(uint8_t code) {
  switch (code) {
    case kNodata:
      return {0, 0, 0, 0};
    case kRoad:
      return {230, 60, 50, 255};
    case kGreenery:
      return {40, 170, 60, 255};
    case kWater:
      return {40, 90, 220, 255};
    case kBackground:
      return {200, 185, 150, 255};
    case kParkingTruth:
      return {255, 150, 0, 255};
    case kRoadLikeRoofTruth:
      return {220, 0, 220, 255};
    case kGlareTruth:
      return {0, 230, 230, 255};
    case kUnclassified:
      return {255, 255, 255, 255};
    default:
      return {128, 128, 128, 255};
  }
}

cv::Vec3b ClassColourBgr(uint8_t code) {
  auto c = ClassColourRgba(code);
  return {c[2], c[1], c[0]};
}

cv::Mat ColourizeLabels(const cv::Mat& labels) {
  SURVEY_CHECK(labels.type() == CV_8UC1);
  cv::Mat lut(1, 256, CV_8UC3);
  for (int i = 0; i < 256; ++i) lut.at<cv::Vec3b>(0, i) = ClassColourBgr(static_cast<uint8_t>(i));
  cv::Mat three;
  cv::cvtColor(labels, three, cv::COLOR_GRAY2BGR);
  cv::Mat out;
  cv::LUT(three, lut, out);
  return out;
}

cv::Mat OverlayLabels(const cv::Mat& image_bgr, const cv::Mat& labels, double alpha) {
  SURVEY_CHECK(image_bgr.size() == labels.size());
  cv::Mat base;
  if (image_bgr.channels() == 1) {
    cv::cvtColor(image_bgr, base, cv::COLOR_GRAY2BGR);
  } else {
    base = image_bgr.clone();
  }
  cv::Mat colours = ColourizeLabels(labels);
  cv::Mat blended;
  cv::addWeighted(base, 1.0 - alpha, colours, alpha, 0.0, blended);
  blended.copyTo(base, labels != kNodata);
  return base;
}

}  // namespace survey::classify

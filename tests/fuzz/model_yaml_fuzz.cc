// The classifier model YAML (classify/model.h): Model::Parse on any text,
// and a model it accepts must build a classifier (which refuses a covariance
// that is not positive definite with IncompatibleError) and classify a small
// image without crashing.
#include <opencv2/core.hpp>

#include <string>

#include "survey/classify/classifier.h"
#include "survey/classify/model.h"

#include "fuzz_support.h"

using survey::classify::Model;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  survey::fuzz::ExpectOnlyInputErrors([&] {
    const Model model = Model::Parse(text, "fuzz.yml");
    survey::classify::ImageClassifier classifier(model);
    survey::raster::Image image;
    image.layout = model.layout;
    const int bands = survey::raster::ColourBandCount(model.layout);
    image.colour = cv::Mat(24, 24, bands == 1 ? CV_8UC1 : CV_8UC3);
    cv::randu(image.colour, 0, 256);
    if (model.layout == survey::raster::BandLayout::kRgbNir) {
      image.nir = cv::Mat(24, 24, CV_8UC1, cv::Scalar(128));
    }
    image.valid = cv::Mat(24, 24, CV_8UC1, cv::Scalar(255));
    image.gsd_m = 0.5;
    cv::Mat labels;
    classifier.Classify(image, image.gsd_m, &labels);
    if (labels.size() != image.colour.size()) survey::fuzz::Finding("label raster size");
  });
  return 0;
}

// The diagnostics of a classification (classify/diagnostics.h): fractions of
// the valid pixels, the domain figures taken from the adaptation or sampled,
// and their JSON and one-line forms.
#include "survey/classify/diagnostics.h"

#include <gtest/gtest.h>

#include <string>

#include "survey/classify/default_model.h"

namespace survey::classify {
namespace {

// 100 pixels: 10 nodata, 45 road, 27 greenery, 9 unclassified, 9 background.
cv::Mat Labels() {
  cv::Mat labels(10, 10, CV_8UC1, cv::Scalar(kRoad));
  uint8_t* p = labels.ptr<uint8_t>(0);
  for (int i = 0; i < 10; ++i) p[i] = kNodata;
  for (int i = 10; i < 37; ++i) p[i] = kGreenery;
  for (int i = 37; i < 46; ++i) p[i] = kUnclassified;
  for (int i = 46; i < 55; ++i) p[i] = kBackground;
  return labels;
}

DomainReport Domain(double road_ratio) {
  DomainReport d;
  d.samples = 100;
  ClassDomain road;
  road.code = kRoad;
  road.mass = 0.5;
  road.domain_ratio = road_ratio;
  d.classes = {road};
  return d;
}

TEST(ClassDiagnostics, FractionsOfTheValidPixelsAndTheAdaptationsDomain) {
  AdaptReport adaptation;
  adaptation.applied = true;
  adaptation.domain_before = Domain(3.0);
  adaptation.domain_after = Domain(1.2);
  const raster::Image unused;
  const Diagnostics d = Diagnose(Model{}, unused, 0.5, Labels(), &adaptation);
  ASSERT_EQ(d.fractions.size(), 4u);
  EXPECT_EQ(d.fractions[0].first, kRoad);
  EXPECT_DOUBLE_EQ(d.Fraction(kRoad), 45.0 / 90.0);
  EXPECT_DOUBLE_EQ(d.Fraction(kGreenery), 27.0 / 90.0);
  EXPECT_DOUBLE_EQ(d.Fraction(kWater), 0.0);
  EXPECT_DOUBLE_EQ(d.Fraction(kBackground), 9.0 / 90.0);
  EXPECT_DOUBLE_EQ(d.Fraction(kUnclassified), 0.0);  // not a class: its own field
  EXPECT_DOUBLE_EQ(d.unclassified, 9.0 / 90.0);
  EXPECT_EQ(d.adaptation, &adaptation);
  EXPECT_DOUBLE_EQ(d.domain.classes[0].domain_ratio, 1.2);  // after the adaptation
  EXPECT_EQ(d.Summary(),
            "classes road 50.0% greenery 30.0% water 0.0% background 10.0%, unclassified "
            "10.0%; out of domain (median d2 / chi-square median): road x1.2");
  const std::string json = d.Json();
  EXPECT_NE(json.find("\"road\": 0.5"), std::string::npos) << json;
  EXPECT_NE(json.find("\"unclassified\": 0.1"), std::string::npos) << json;
  EXPECT_NE(json.find("\"domain_ratio\": 1.2"), std::string::npos) << json;
  EXPECT_NE(json.find("\"adaptation\""), std::string::npos) << json;

  // An adaptation that fell back: the domain before it.
  adaptation.applied = false;
  EXPECT_DOUBLE_EQ(
      Diagnose(Model{}, unused, 0.5, Labels(), &adaptation).domain.classes[0].domain_ratio, 3.0);
}

TEST(ClassDiagnostics, WithoutAdaptationTheModelIsSampledOnTheImage) {
  raster::Image image;
  image.colour = cv::Mat(96, 96, CV_8UC3, cv::Scalar(90, 90, 90));
  image.valid = cv::Mat(96, 96, CV_8UC1, cv::Scalar(255));
  image.gsd_m = 0.5;
  const Model& model = DefaultModel(raster::BandLayout::kRgb, 0.5);
  const cv::Mat labels(96, 96, CV_8UC1, cv::Scalar(kRoad));
  const Diagnostics d = Diagnose(model, image, 0.5, labels, nullptr);
  EXPECT_EQ(d.adaptation, nullptr);
  EXPECT_GT(d.domain.samples, 0);
  EXPECT_FALSE(d.domain.classes.empty());
  EXPECT_DOUBLE_EQ(d.Fraction(kRoad), 1.0);
  EXPECT_EQ(d.Json().find("\"adaptation\""), std::string::npos);
}

TEST(ClassDiagnostics, AllNodataGivesZeroFractions) {
  const cv::Mat labels(4, 4, CV_8UC1, cv::Scalar(kNodata));
  AdaptReport adaptation;
  const Diagnostics d = Diagnose(Model{}, raster::Image{}, 0.5, labels, &adaptation);
  EXPECT_EQ(d.Fraction(kRoad), 0.0);
  EXPECT_EQ(d.unclassified, 0.0);
}

}  // namespace
}  // namespace survey::classify

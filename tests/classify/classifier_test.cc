#include "survey/classify/classifier.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <fstream>
#include <limits>

#include "survey/classify/evaluation.h"
#include "survey/classify/training.h"

#include "test_support.h"

namespace survey::classify {
namespace {

// An RGB training image of w x h at 0.5 m, all valid; colours and labels to fill.
TrainingImage BlankTrainingImage(int w, int h) {
  TrainingImage ti;
  ti.gsd_m = 0.5;
  ti.image.layout = raster::BandLayout::kRgb;
  ti.image.colour = cv::Mat(h, w, CV_8UC3);
  ti.image.valid = cv::Mat(h, w, CV_8UC1, cv::Scalar(255));
  ti.labels = cv::Mat(h, w, CV_8UC1);
  return ti;
}

// Four vertical stripes of class-like colour and texture, with per-pixel noise.
TrainingImage Stripes(uint64_t seed, bool noise = true) {
  const int w = 256, h = 160;
  TrainingImage ti = BlankTrainingImage(w, h);
  const cv::Scalar colours[4] = {{105, 108, 110}, {50, 120, 60}, {90, 60, 30}, {140, 170, 200}};
  const double texture[4] = {4, 25, 2, 8};
  cv::RNG rng(seed);
  for (int k = 0; k < 4; ++k) {
    cv::Rect r(k * w / 4, 0, w / 4, h);
    cv::Mat tile(h, w / 4, CV_8UC3, colours[k]);
    if (noise) {
      cv::Mat n(tile.size(), CV_32FC3);
      rng.fill(n, cv::RNG::NORMAL, 0, texture[k]);
      if (k == 1) cv::GaussianBlur(n, n, cv::Size(0, 0), 1.5);
      cv::Mat f;
      tile.convertTo(f, CV_32FC3);
      f += n;
      f.convertTo(tile, CV_8UC3);
    }
    tile.copyTo(ti.image.colour(r));
    ti.labels(r).setTo(kClasses[k]);
  }
  ti.source = "stripes";
  return ti;
}

TEST(Classifier, SeparatesSyntheticClassesOnAnotherImage) {
  TrainOptions options;
  Model model = Train({Stripes(1)}, options);
  ASSERT_EQ(model.classes.size(), 4u);
  TrainingImage test = Stripes(2);
  ImageClassifier classifier(model);
  cv::Mat labels;
  classifier.Classify(test.image, test.gsd_m, &labels);
  ClassificationReport report = EvaluateClassification(labels, test.labels);
  EXPECT_GT(report.overall_accuracy, 0.95);
  EXPECT_GT(report.score(kRoad).iou, 0.9);
  EXPECT_GT(report.score(kWater).iou, 0.9);
}

TEST(Classifier, RoadIgnoresFrequencyFeaturesByDefault) {
  Model model = Train({Stripes(1)}, TrainOptions{});
  const ClassModel* road = model.Find(kRoad);
  ASSERT_NE(road, nullptr);
  const int ni = model.intensity_count;
  // Intensity-frequency cross covariance is zero, frequency block is pooled.
  EXPECT_EQ(road->covariance.topRightCorner(ni, model.dims() - ni).norm(), 0.0);
  const ClassModel* green = model.Find(kGreenery);
  EXPECT_GT(green->covariance.topRightCorner(ni, model.dims() - ni).norm(), 0.0);

  TrainOptions all;
  all.road_uses_frequency = true;
  Model model2 = Train({Stripes(1)}, all);
  EXPECT_GT(model2.Find(kRoad)->covariance.topRightCorner(ni, model.dims() - ni).norm(), 0.0);
}

TEST(Classifier, RejectsOutliersAndKeepsNodata) {
  Model model = Train({Stripes(1)}, TrainOptions{});
  TrainingImage test = Stripes(3);
  test.image.colour(cv::Rect(0, 0, 40, 40)).setTo(cv::Scalar(255, 0, 255));  // magenta
  test.image.valid(cv::Rect(200, 100, 20, 20)).setTo(0);
  ImageClassifier classifier(model);
  cv::Mat labels;
  classifier.Classify(test.image, test.gsd_m, &labels);
  EXPECT_EQ(labels.at<uint8_t>(20, 20), kUnclassified);
  EXPECT_EQ(labels.at<uint8_t>(110, 210), kNodata);
  EXPECT_EQ(cv::countNonZero(labels(cv::Rect(200, 100, 20, 20))), 0);

  model.rejection_probability = 1.0;  // rejection off
  ImageClassifier no_reject(model);
  no_reject.Classify(test.image, test.gsd_m, &labels);
  EXPECT_NE(labels.at<uint8_t>(20, 20), kUnclassified);
}

TEST(Classifier, RefusesAnotherBandLayout) {
  Model model = Train({Stripes(1)}, TrainOptions{});
  raster::Image gray;
  gray.layout = raster::BandLayout::kGray;
  gray.colour = cv::Mat(32, 32, CV_8UC1, cv::Scalar(100));
  ImageClassifier classifier(model);
  cv::Mat labels;
  EXPECT_THROW(classifier.Classify(gray, 0.5, &labels), IncompatibleError);
}

TEST(Training, ConstantColourClassIsRegularised) {
  // No noise at all: every class covariance is singular before the ridge.
  Model model = Train({Stripes(1, /*noise=*/false)}, TrainOptions{});
  TrainingImage test = Stripes(1, false);
  ImageClassifier classifier(model);
  cv::Mat labels;
  classifier.Classify(test.image, test.gsd_m, &labels);
  // Stripe interiors (away from the texture windows at the borders).
  EXPECT_EQ(labels.at<uint8_t>(80, 32), kRoad);
  EXPECT_EQ(labels.at<uint8_t>(80, 96), kGreenery);
  EXPECT_EQ(labels.at<uint8_t>(80, 160), kWater);
  EXPECT_EQ(labels.at<uint8_t>(80, 224), kBackground);
}

TEST(Training, RefusesEmptyAndTooSmallLabelSets) {
  TrainingImage ti = Stripes(1);
  TrainingImage empty = ti;
  empty.labels.setTo(0);
  EXPECT_THROW(Train({empty}, TrainOptions{}), InputError);

  TrainingImage one = ti;
  one.labels.setTo(kRoad);
  EXPECT_THROW(Train({one}, TrainOptions{}), InputError) << "one class is not a classifier";

  TrainingImage tiny = ti;
  tiny.labels(cv::Rect(64, 0, 64, 160)).setTo(0);        // no greenery
  tiny.labels(cv::Rect(70, 10, 3, 3)).setTo(kGreenery);  // 1 px after erosion
  try {
    Train({tiny}, TrainOptions{});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("greenery"), std::string::npos) << e.what();
  }
}

// Copies `from` to `to` with the first `what` replaced by `with`; false if
// `what` is not there.
bool RewriteLine(const std::string& from,
                 const std::string& what,
                 const std::string& with,
                 const std::string& to) {
  std::ifstream in(from);
  std::string text(std::istreambuf_iterator<char>(in), {});
  const auto pos = text.find(what);
  if (pos == std::string::npos) return false;
  text.replace(pos, what.size(), with);
  std::ofstream(to) << text;
  return true;
}

TEST(Model, SaveLoadRoundTripAndVersionCheck) {
  testing::TempDir tmp;
  Model model = Train({Stripes(1)}, TrainOptions{});
  const std::string path = tmp.Path("model.yml");
  model.Save(path);
  Model loaded = Model::Load(path);
  EXPECT_EQ(loaded.layout, model.layout);
  EXPECT_EQ(loaded.feature_names, model.feature_names);
  ASSERT_EQ(loaded.classes.size(), model.classes.size());
  for (size_t i = 0; i < model.classes.size(); ++i) {
    EXPECT_NEAR((loaded.classes[i].mean - model.classes[i].mean).norm(), 0.0, 1e-9);
    EXPECT_NEAR((loaded.classes[i].covariance - model.classes[i].covariance).norm(), 0.0, 1e-9);
  }
  // Same labels from the reloaded model.
  TrainingImage test = Stripes(4);
  cv::Mat a, b;
  ImageClassifier(model).Classify(test.image, test.gsd_m, &a);
  ImageClassifier(loaded).Classify(test.image, test.gsd_m, &b);
  EXPECT_EQ(cv::countNonZero(a != b), 0);

  // A newer format version is refused.
  ASSERT_TRUE(RewriteLine(path, "format_version: 1", "format_version: 9", tmp.Path("newer.yml")));
  EXPECT_THROW(Model::Load(tmp.Path("newer.yml")), IncompatibleError);
  EXPECT_THROW(Model::Load(tmp.Path("missing.yml")), InputError);
  {
    std::ofstream out(tmp.Path("junk.yml"));
    out << "this is: [not a model";
  }
  EXPECT_THROW(Model::Load(tmp.Path("junk.yml")), InputError);
}

// Nesting the YAML reader would recurse into without bound is refused
// before parsing (50,000 '[' crashed it), naming the file and the line;
// the nesting a model has (flow lists in a mapping in a sequence) is not.
TEST(Model, DeepNestingIsRefusedBeforeParsing) {
  testing::TempDir tmp;
  const std::string head = "%YAML:1.0\n---\nformat: survey-ml-classifier\n";
  const std::pair<std::string, std::string> cases[] = {
      {"flow", "classes: " + std::string(50000, '[') + "\n"},
      {"mapping", "classes: " + std::string(65, '{') + "\n"},
      {"dashes",
       "classes:\n" +
           [] {
             std::string s;
             for (int i = 0; i < 100; ++i) s += "- ";
             return s + "1\n";
           }()},
      {"indent", "a:\n" + std::string(300, ' ') + "b: 1\n"},
  };
  for (const auto& [name, body] : cases) {
    SCOPED_TRACE(name);
    const std::string path = tmp.Path(name + ".yml");
    std::ofstream(path) << head << body;
    try {
      Model::Load(path);
      ADD_FAILURE() << "loaded";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(path + ": not a model file (YAML nested deeper than 64", 0), 0u) << what;
      EXPECT_NE(what.find(name == "indent" || name == "dashes" ? "line 5" : "line 4"),
                std::string::npos)
          << what;
    }
  }
  // Brackets in quotes and comments do not count; 64 levels are allowed.
  const std::string path = tmp.Path("ok.yml");
  std::ofstream(path) << head << "a: '" << std::string(100, '[') << "' # " << std::string(100, '{')
                      << "\nb: " << std::string(64, '[') << std::string(64, ']') << "\n";
  try {
    Model::Load(path);
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find("nested"), std::string::npos) << e.what();
  } catch (const IncompatibleError&) {
  }
}

// Grey stripes: road in three materials (dark, mid, light grey) and
// background in two that lie between them (labels road, background, road,
// background, road). One Gaussian per class cannot hold this: the quadratic
// rule gives the middle grey to the narrower background Gaussian. A
// three-component road mixture separates every stripe.
TrainingImage Materials(uint64_t seed) {
  const int w = 250, h = 120;
  const uint8_t grey[5] = {60, 95, 130, 165, 200};
  TrainingImage ti = BlankTrainingImage(w, h);
  cv::RNG rng(seed);
  for (int k = 0; k < 5; ++k) {
    const cv::Rect r(k * w / 5, 0, w / 5, h);
    cv::Mat f(h, w / 5, CV_32FC3, cv::Scalar::all(grey[k]));
    cv::Mat n(f.size(), CV_32FC3);
    rng.fill(n, cv::RNG::NORMAL, 0, 3);
    f += n;
    f.convertTo(ti.image.colour(r), CV_8UC3);
    ti.labels(r).setTo(k % 2 == 0 ? kRoad : kBackground);
  }
  ti.source = "materials";
  return ti;
}

TEST(Training, MixtureHoldsAClassOfSeveralMaterials) {
  const TrainingImage test = Materials(2);
  // Scored away from the stripe borders (the variance and Gabor windows mix
  // neighbouring stripes there).
  const cv::Rect inner_cols[5] = {
      {8, 0, 34, 120}, {58, 0, 34, 120}, {108, 0, 34, 120}, {158, 0, 34, 120}, {208, 0, 34, 120}};
  auto stripe_accuracy = [&](const Model& model, int k) {
    cv::Mat labels;
    ImageClassifier(model).Classify(test.image, test.gsd_m, &labels);
    const cv::Mat roi = labels(inner_cols[k]);
    return cv::countNonZero(roi == test.labels.at<uint8_t>(0, k * 50)) /
           static_cast<double>(roi.total());
  };
  TrainOptions one;
  const Model single = Train({Materials(1)}, one);
  EXPECT_EQ(single.classes.size(), 2u);
  EXPECT_LT(stripe_accuracy(single, 2), 0.2) << "the middle road grey goes to background";

  TrainOptions three;
  three.components = 3;
  const Model mixture = Train({Materials(1)}, three);
  EXPECT_EQ(mixture.ComponentCount(kRoad), 3);
  EXPECT_GE(mixture.ComponentCount(kBackground), 2);
  double prior_sum = 0.0;
  for (const ClassModel& c : mixture.classes) prior_sum += c.prior;
  EXPECT_NEAR(prior_sum, 1.0, 1e-9);
  for (int k = 0; k < 5; ++k) EXPECT_GT(stripe_accuracy(mixture, k), 0.97) << "stripe " << k;

  // Deterministic, and saved as format version 2 that reloads to the same
  // labels; a version 1 file may not repeat a class.
  const Model again = Train({Materials(1)}, three);
  ASSERT_EQ(again.classes.size(), mixture.classes.size());
  for (size_t i = 0; i < again.classes.size(); ++i) {
    EXPECT_EQ((again.classes[i].mean - mixture.classes[i].mean).norm(), 0.0);
  }
  testing::TempDir tmp;
  mixture.Save(tmp.Path("m.yml"));
  const Model loaded = Model::Load(tmp.Path("m.yml"));
  EXPECT_EQ(loaded.classes.size(), mixture.classes.size());
  EXPECT_GT(stripe_accuracy(loaded, 2), 0.97);
  ASSERT_TRUE(
      RewriteLine(tmp.Path("m.yml"), "format_version: 2", "format_version: 1", tmp.Path("v1.yml")));
  EXPECT_THROW(Model::Load(tmp.Path("v1.yml")), IncompatibleError);
  three.components = 5;
  EXPECT_THROW(Train({Materials(1)}, three), OptionError);
}

TEST(Model, ChiSquareQuantile) {
  // Reference values: chi2.ppf(0.999, k) = 16.266 (k=3), 24.322 (k=7).
  EXPECT_NEAR(ChiSquareQuantile(3, 0.999), 16.2662, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(7, 0.999), 24.3219, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(7, 0.99), 18.4753, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(2, 0.95), 5.99146, 1e-4);  // -2 ln(0.05)
}

TEST(Evaluation, HandComputedConfusion) {
  // truth:  R R G W | predicted: R G G 255 ; one nodata and one ignored pixel
  cv::Mat truth = (cv::Mat_<uint8_t>(1, 6) << 1, 1, 2, 3, 0, 6);
  cv::Mat pred = (cv::Mat_<uint8_t>(1, 6) << 1, 2, 2, 255, 1, 1);
  ClassificationReport r = EvaluateClassification(pred, truth);
  EXPECT_EQ(r.evaluated_pixels, 4);
  EXPECT_DOUBLE_EQ(r.overall_accuracy, 0.5);
  EXPECT_DOUBLE_EQ(r.score(kRoad).precision, 1.0);
  EXPECT_DOUBLE_EQ(r.score(kRoad).recall, 0.5);
  EXPECT_DOUBLE_EQ(r.score(kRoad).iou, 0.5);
  EXPECT_DOUBLE_EQ(r.score(kGreenery).iou, 0.5);  // tp 1, fp 1
  EXPECT_DOUBLE_EQ(r.score(kWater).recall, 0.0);
  EXPECT_TRUE(std::isnan(r.score(kBackground).precision));
  EXPECT_NE(r.ToJson().find("\"iou\""), std::string::npos);
}

}  // namespace
}  // namespace survey::classify

namespace survey::classify {
namespace {

TEST(Classifier, CoarseToFineAgreesWithExact) {
  Model model = Train({Stripes(1)}, TrainOptions{});
  TrainingImage test = Stripes(5);
  // Add small blobs and a thin line so class borders are not just straight.
  cv::circle(test.image.colour, {60, 80}, 9, cv::Scalar(50, 120, 60), -1);
  cv::line(test.image.colour, {140, 10}, {250, 150}, cv::Scalar(105, 108, 110), 3);
  ClassifierOptions exact_options;
  exact_options.coarse_to_fine = false;
  cv::Mat fast, exact;
  ImageClassifier(model).Classify(test.image, test.gsd_m, &fast);
  ImageClassifier(model, exact_options).Classify(test.image, test.gsd_m, &exact);
  const double agreement = 1.0 - cv::countNonZero(fast != exact) / double(fast.total());
  EXPECT_GT(agreement, 0.99);
}

// ImageClassifier classifies row by row without whole feature planes; that
// must be exactly Classifier::Classify on the planes FeatureExtractor gives
// (what training sees), and last_features() must be those planes.
TEST(Classifier, RowWiseImageClassifierEqualsPlanes) {
  Model model = Train({Stripes(1)}, TrainOptions{});
  TrainingImage test = Stripes(6);
  cv::circle(test.image.colour, {60, 80}, 9, cv::Scalar(50, 120, 60), -1);
  test.image.valid(cv::Rect(0, 0, 20, 20)).setTo(0);
  ClassifierOptions options;
  options.coarse_to_fine = false;
  ImageClassifier image_classifier(model, options);
  cv::Mat rows;
  image_classifier.Classify(test.image, test.gsd_m, &rows);
  FeatureExtractor extractor(model.features);
  FeatureStack planes;
  extractor.Compute(test.image, test.gsd_m, &planes);
  Classifier classifier(model, options);
  cv::Mat whole;
  classifier.Classify(planes, test.image.valid, &whole);
  EXPECT_EQ(cv::countNonZero(rows != whole), 0);
  EXPECT_EQ(rows.at<uint8_t>(5, 5), kNodata);
  const FeatureStack& last = image_classifier.last_features();
  ASSERT_EQ(last.size(), planes.size());
  for (int k = 0; k < planes.size(); ++k) {
    EXPECT_EQ(cv::norm(last.planes[k], planes.planes[k], cv::NORM_INF), 0.0) << planes.names[k];
  }
}

}  // namespace
}  // namespace survey::classify

#include "survey/classify/labels.h"

namespace survey::classify {
namespace {

TEST(Labels, PolygonsFillPixelCentresAndWidthsAreChecked) {
  testing::TempDir tmp;
  // 5 m x 5 m square on pixel boundaries at 0.5 m: exactly 10 x 10 pixels,
  // as gdal_rasterize gives.
  raster::GeoRef ref = raster::GeoRef::FromEpsg(32615, 362000.0, 4105000.0, 0.5);
  {
    std::ofstream gj(tmp.Path("square.geojson"));
    gj << R"({"type":"FeatureCollection","crs":{"type":"name","properties":{"name":"EPSG:32615"}},)"
          R"("features":[{"type":"Feature","properties":{"class":"water"},"geometry":)"
          R"({"type":"Polygon","coordinates":[[[362005,4104995],[362010,4104995],)"
          R"([362010,4104990],[362005,4104990],[362005,4104995]]]}}]})";
  }
  cv::Mat labels =
      RasterizeVectorLabels(tmp.Path("square.geojson"), ref, {64, 64}, 0.5, VectorLabelOptions{});
  EXPECT_EQ(cv::countNonZero(labels == kWater), 100);
  EXPECT_EQ(labels.at<uint8_t>(10, 10), kWater);
  EXPECT_EQ(labels.at<uint8_t>(19, 19), kWater);
  EXPECT_EQ(labels.at<uint8_t>(20, 20), 0);
  {
    std::ofstream gj(tmp.Path("wide.geojson"));
    gj << R"({"type":"FeatureCollection","crs":{"type":"name","properties":{"name":"EPSG:32615"}},)"
          R"("features":[{"type":"Feature","properties":{"width_m":100000},"geometry":)"
          R"({"type":"LineString","coordinates":[[362005,4104995],[362010,4104995]]}}]})";
  }
  EXPECT_THROW(
      RasterizeVectorLabels(tmp.Path("wide.geojson"), ref, {64, 64}, 0.5, VectorLabelOptions{}),
      InputError);
}

TEST(Model, NonFiniteAndCorruptModelsAreRefused) {
  testing::TempDir tmp;
  Model model = Train({Stripes(1)}, TrainOptions{});
  model.classes[0].mean[0] = std::numeric_limits<double>::quiet_NaN();
  model.Save(tmp.Path("nan.yml"));
  EXPECT_THROW(Model::Load(tmp.Path("nan.yml")), IncompatibleError);
  Model good = Train({Stripes(1)}, TrainOptions{});
  good.Save(tmp.Path("good.yml"));
  std::string text;
  {
    std::ifstream in(tmp.Path("good.yml"));
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  {
    std::ofstream out(tmp.Path("cut.yml"));
    out << text.substr(0, text.size() / 2);
  }
  try {
    Model::Load(tmp.Path("cut.yml"));
    FAIL() << "a truncated model loaded";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
  }
  // Found by tests/fuzz/model_yaml: a sample count beyond int64 (undefined
  // in the conversion), negative or NaN is refused, naming the file.
  const size_t at = text.find("samples: ");
  ASSERT_NE(at, std::string::npos);
  const size_t end = text.find('\n', at);
  for (const char* samples : {"1.7976931348623157e+308", "-3.", ".nan"}) {
    SCOPED_TRACE(samples);
    std::string bad = text;
    bad.replace(at, end - at, std::string("samples: ") + samples);
    try {
      Model::Parse(bad, "bad.yml");
      ADD_FAILURE() << "parsed";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("bad.yml: ", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace survey::classify

#include <Eigen/Cholesky>

#include "isa_support.h"

namespace survey::classify {
namespace {

// ClassifyRow against the rule in double (Mahalanobis d2 + log det - 2 log
// prior, least wins), on the features of a held-out image, whole rows and
// windows of 1-40 pixels at offsets 0-16: the 16- and 8-pixel blocks and the
// scalar tail at every alignment. Labels may differ only at near ties (the
// float kernels round differently from double).
class ClassifierRowKernels : public testing::IsaTest {};

TEST_P(ClassifierRowKernels, EqualTheRuleInDouble) {
  int compared = 0, near_ties = 0, wrong = 0;
  const Model trained = Train({Stripes(1)}, TrainOptions{});
  ASSERT_EQ(trained.classes.size(), 4u);
  // 4 entries, 5 (no instantiation: the generic loop) and 8 (mixture-like:
  // each class twice, the copy's mean shifted).
  for (int entries_count : {4, 5, 8}) {
    Model model = trained;
    model.rejection_probability = 1.0;  // argmin only
    for (int c = 0; model.classes.size() < static_cast<size_t>(entries_count); ++c) {
      ClassModel copy = trained.classes[c];
      copy.mean += 0.7 * copy.covariance.diagonal().cwiseSqrt();
      copy.prior *= 0.5;
      model.classes.push_back(copy);
    }
    Classifier classifier(model);
    const TrainingImage test = Stripes(7);
    FeatureExtractor extractor(model.features);
    FeatureStack planes;
    extractor.Compute(test.image, test.gsd_m, &planes);
    const int d = planes.size(), w = test.image.colour.cols;
    struct Entry {
      Eigen::VectorXd mean;
      Eigen::MatrixXd inverse;
      double offset;
      ClassCode code;
    };
    std::vector<Entry> entries;
    for (const ClassModel& c : model.classes) {
      Eigen::LLT<Eigen::MatrixXd> llt(c.covariance);
      const Eigen::MatrixXd l = llt.matrixL();
      double log_det = 0.0;
      for (int i = 0; i < d; ++i) log_det += 2.0 * std::log(l(i, i));
      entries.push_back({c.mean,
                         llt.solve(Eigen::MatrixXd::Identity(d, d)),
                         log_det - 2.0 * std::log(std::max(c.prior, 1e-6)),
                         c.code});
    }
    std::vector<uint8_t> labels(w);
    for (int r = 0; r < test.image.colour.rows; r += 9) {
      for (int offset : {0, 1, 5, 8, 16}) {
        for (int width : {w - offset, 1, 7, 8, 9, 15, 16, 17, 23, 24, 31, 33, 40}) {
          const float* x[16];
          for (int k = 0; k < d; ++k) x[k] = planes.planes[k].ptr<float>(r) + offset;
          classifier.ClassifyRow(x, width, labels.data());
          for (int i = 0; i < width; ++i) {
            double best = 1e300, second = 1e300;
            ClassCode code = kUnclassified;
            for (const Entry& e : entries) {
              double c[16], score = e.offset;
              for (int k = 0; k < d; ++k) c[k] = x[k][i] - e.mean[k];
              for (int k = 0; k < d; ++k) {
                for (int j = 0; j < d; ++j) score += c[k] * e.inverse(k, j) * c[j];
              }
              if (score < best) {
                second = best;
                best = score;
                code = e.code;
              } else {
                second = std::min(second, score);
              }
            }
            const bool tie = second - best < 1e-4 * std::max(1.0, std::abs(best));
            near_ties += tie;
            wrong += !tie && labels[i] != code;
            ++compared;
          }
        }
      }
    }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_LT(near_ties, compared / 1000);
  EXPECT_GT(compared, 120000);
}
SURVEY_ISA_TEST_SUITE(ClassifierRowKernels);

}  // namespace
}  // namespace survey::classify

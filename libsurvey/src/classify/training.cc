#include "survey/classify/training.h"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>

#include "survey/util/error.h"

namespace survey::classify {
namespace {

struct Accumulator {
  int64_t n = 0;
  int64_t labelled = 0;
  Eigen::VectorXd sum;
  Eigen::MatrixXd sum_outer;
  void Init(int d) {
    sum = Eigen::VectorXd::Zero(d);
    sum_outer = Eigen::MatrixXd::Zero(d, d);
  }
  void Add(const Eigen::VectorXd& x) {
    ++n;
    sum += x;
    sum_outer.selfadjointView<Eigen::Lower>().rankUpdate(x);
  }
  void Merge(const Accumulator& o) {
    n += o.n;
    sum += o.sum;
    sum_outer += o.sum_outer;
  }
  Eigen::VectorXd Mean() const { return sum / static_cast<double>(n); }
  Eigen::MatrixXd Covariance() const {
    Eigen::MatrixXd full = sum_outer.selfadjointView<Eigen::Lower>();
    const Eigen::VectorXd mu = Mean();
    return (full - static_cast<double>(n) * mu * mu.transpose()) /
           static_cast<double>(std::max<int64_t>(1, n - 1));
  }
};

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

void Regularise(Eigen::MatrixXd* cov, double ridge_relative) {
  const int d = static_cast<int>(cov->rows());
  const double ridge = ridge_relative * cov->trace() / d + 1e-4;
  *cov += ridge * Eigen::MatrixXd::Identity(d, d);
}

}  // namespace

void TrainOptions::Check() const {
  features.Check();
  if (max_samples_per_class < 1000 || max_samples_per_class > 100000000) {
    throw OptionError(
        StrCat("max_samples_per_class must be in [1000, 1e8], got ", max_samples_per_class));
  }
  if (min_samples_per_class < 0) throw OptionError("min_samples_per_class must be >= 0");
  if (erode_px < 0 || erode_px > 10) {
    throw OptionError(StrCat("erode_px must be in [0, 10], got ", erode_px));
  }
  if (!(rejection_probability > 0.0 && rejection_probability <= 1.0)) {
    throw OptionError(
        StrCat("rejection_probability must be in (0, 1], got ", rejection_probability));
  }
  if (!(ridge_relative >= 0.0 && ridge_relative <= 1.0)) {
    throw OptionError("ridge_relative must be in [0, 1]");
  }
}

Model Train(const std::vector<TrainingImage>& images,
            const TrainOptions& options,
            TrainReport* report) {
  options.Check();
  if (images.empty()) throw InputError("no training images");
  const raster::BandLayout layout = images[0].image.layout;
  Model model;
  model.layout = layout;
  model.features = options.features;
  model.feature_names = FeatureNames(options.features, layout, &model.intensity_count);
  model.road_uses_frequency = options.road_uses_frequency;
  model.rejection_probability = options.rejection_probability;
  model.software_version = SURVEY_VERSION;
  model.created_utc = UtcNow();
  const int d = model.dims();

  Accumulator acc[kNumClasses];
  Accumulator pooled;
  for (auto& a : acc) a.Init(d);
  pooled.Init(d);

  FeatureExtractor extractor(options.features);
  FeatureStack features;
  const cv::Mat kernel = cv::getStructuringElement(
      cv::MORPH_RECT, cv::Size(2 * options.erode_px + 1, 2 * options.erode_px + 1));
  Eigen::VectorXd x(d);
  for (const TrainingImage& ti : images) {
    if (ti.image.layout != layout) {
      throw InputError(StrCat("training image ",
                              ti.source,
                              " has band layout '",
                              raster::BandLayoutName(ti.image.layout),
                              "', the first has '",
                              raster::BandLayoutName(layout),
                              "'"));
    }
    if (ti.labels.size() != ti.image.colour.size() || ti.labels.type() != CV_8UC1) {
      throw InputError(StrCat("labels of ", ti.source, " do not match the image size"));
    }
    extractor.Compute(ti.image, ti.gsd_m, &features);
    cv::Mat classes(ti.labels.size(), CV_8UC1);
    for (int r = 0; r < classes.rows; ++r) {
      const uint8_t* in = ti.labels.ptr<uint8_t>(r);
      uint8_t* out = classes.ptr<uint8_t>(r);
      for (int c = 0; c < classes.cols; ++c) out[c] = TrainingClassOf(in[c]);
    }
    if (!ti.image.valid.empty()) classes.setTo(0, ti.image.valid == 0);
    for (int k = 0; k < kNumClasses; ++k) {
      cv::Mat mask = classes == kClasses[k];
      acc[k].labelled += cv::countNonZero(mask);
      if (options.erode_px > 0) cv::erode(mask, mask, kernel);
      std::vector<cv::Point> points;
      cv::findNonZero(mask, points);
      if (points.empty()) continue;
      const size_t stride = std::max<size_t>(
          1, (points.size() + options.max_samples_per_class - 1) / options.max_samples_per_class);
      Accumulator local;
      local.Init(d);
      for (size_t i = 0; i < points.size(); i += stride) {
        for (int f = 0; f < d; ++f) x[f] = features.planes[f].at<float>(points[i]);
        local.Add(x);
      }
      acc[k].Merge(local);
      pooled.Merge(local);
    }
  }

  const int64_t min_samples =
      options.min_samples_per_class > 0 ? options.min_samples_per_class : 10 * d;
  int64_t total = 0;
  int trained = 0;
  for (int k = 0; k < kNumClasses; ++k) {
    if (acc[k].n == 0) continue;
    if (acc[k].n < min_samples) {
      throw InputError(StrCat("class ",
                              ClassName(kClasses[k]),
                              " has ",
                              acc[k].n,
                              " training pixels (after a ",
                              options.erode_px,
                              " px erosion); at least ",
                              min_samples,
                              " are needed for a ",
                              d,
                              "-feature Gaussian: label more of it, or none at all"));
    }
    total += acc[k].n;
    ++trained;
  }
  if (trained < 2) {
    throw InputError(StrCat("empty label set: ",
                            trained == 0 ? "no" : "only one",
                            " class has training pixels; at least two are needed"));
  }
  const int ni = model.intensity_count;
  const Eigen::VectorXd pooled_mean = pooled.Mean();
  Eigen::MatrixXd pooled_cov = pooled.Covariance();
  for (int k = 0; k < kNumClasses; ++k) {
    if (acc[k].n == 0) continue;
    ClassModel c;
    c.code = kClasses[k];
    c.sample_count = acc[k].n;
    c.prior = options.uniform_priors ? 1.0 / trained
                                     : static_cast<double>(acc[k].n) / static_cast<double>(total);
    c.mean = acc[k].Mean();
    c.covariance = acc[k].Covariance();
    if (c.code == kRoad && !options.road_uses_frequency && ni < d) {
      // Block-diagonal: road intensity block, pooled frequency block.
      const int nf = d - ni;
      c.mean.tail(nf) = pooled_mean.tail(nf);
      c.covariance.topRightCorner(ni, nf).setZero();
      c.covariance.bottomLeftCorner(nf, ni).setZero();
      c.covariance.bottomRightCorner(nf, nf) = pooled_cov.bottomRightCorner(nf, nf);
    }
    Regularise(&c.covariance, options.ridge_relative);
    model.classes.push_back(c);
    if (report) {
      report->samples.emplace_back(c.code, c.sample_count);
    }
  }
  if (report) {
    for (int k = 0; k < kNumClasses; ++k) {
      report->labelled_pixels.emplace_back(kClasses[k], acc[k].labelled);
    }
  }
  for (const auto& ti : images) model.training_sources.push_back(ti.source);
  return model;
}

}  // namespace survey::classify

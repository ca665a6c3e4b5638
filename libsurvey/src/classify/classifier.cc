#include "survey/classify/classifier.h"

#include <Eigen/Cholesky>

#include <cmath>
#include <limits>

#include "survey/util/error.h"

namespace survey::classify {
namespace {

constexpr int kMaxDims = 16;
constexpr int kMaxClasses = 8;

}  // namespace

Classifier::Classifier(const Model& model) : model_(model) {
  const int d = model.dims();
  SURVEY_CHECK(d > 0 && d <= kMaxDims) << "feature dimension " << d;
  SURVEY_CHECK(!model.classes.empty() && model.classes.size() <= kMaxClasses);
  for (const auto& c : model.classes) {
    Eigen::LLT<Eigen::MatrixXd> llt(c.covariance);
    if (llt.info() != Eigen::Success) {
      throw IncompatibleError(StrCat("class ", ClassName(c.code),
                                     ": covariance is not positive definite"));
    }
    const Eigen::MatrixXd l = llt.matrixL();
    const Eigen::MatrixXd w = l.triangularView<Eigen::Lower>().solve(
        Eigen::MatrixXd::Identity(d, d));
    ClassTerms t;
    t.code = c.code;
    t.mean.resize(d);
    t.whitening.assign(static_cast<size_t>(d) * d, 0.0f);
    for (int i = 0; i < d; ++i) {
      t.mean[i] = static_cast<float>(c.mean[i]);
      for (int j = 0; j <= i; ++j) t.whitening[i * d + j] = static_cast<float>(w(i, j));
    }
    double log_det = 0.0;
    for (int i = 0; i < d; ++i) log_det += 2.0 * std::log(l(i, i));
    const double prior = std::max(c.prior, 1e-6);
    t.offset = static_cast<float>(log_det - 2.0 * std::log(prior));
    terms_.push_back(std::move(t));
  }
  reject_d2_ = model.rejection_probability >= 1.0
                   ? std::numeric_limits<float>::infinity()
                   : static_cast<float>(ChiSquareQuantile(d, model.rejection_probability));
}

void Classifier::Classify(const FeatureStack& features, const cv::Mat& valid,
                          cv::Mat* labels) const {
  const int d = model_.dims();
  SURVEY_CHECK(features.size() == d) << "feature stack has " << features.size()
                                     << " planes, model " << d;
  const cv::Size size = features.planes[0].size();
  SURVEY_CHECK(valid.empty() || (valid.size() == size && valid.type() == CV_8UC1));
  labels->create(size, CV_8UC1);
  const int n = size.width;
  const int nc = static_cast<int>(terms_.size());
  // Row buffers: centred features, whitened accumulator, per-class scores.
  std::vector<float> centred(static_cast<size_t>(d) * n), y(n), d2(n), best(n), best_d2(n);
  std::vector<uint8_t> best_code(n);
  const float* x[kMaxDims];
  for (int r = 0; r < size.height; ++r) {
    for (int k = 0; k < d; ++k) x[k] = features.planes[k].ptr<float>(r);
    std::fill(best.begin(), best.end(), std::numeric_limits<float>::infinity());
    for (int ci = 0; ci < nc; ++ci) {
      const ClassTerms& t = terms_[ci];
      for (int k = 0; k < d; ++k) {
        float* __restrict c = centred.data() + static_cast<size_t>(k) * n;
        const float* __restrict xk = x[k];
        const float mu = t.mean[k];
        for (int i = 0; i < n; ++i) c[i] = xk[i] - mu;
      }
      std::fill(d2.begin(), d2.end(), 0.0f);
      // d^2 = |W (x - mu)|^2, row by row of the triangular W.
      for (int k = 0; k < d; ++k) {
        float* __restrict yy = y.data();
        std::fill(y.begin(), y.end(), 0.0f);
        for (int j = 0; j <= k; ++j) {
          const float wkj = t.whitening[k * d + j];
          const float* __restrict c = centred.data() + static_cast<size_t>(j) * n;
          for (int i = 0; i < n; ++i) yy[i] += wkj * c[i];
        }
        float* __restrict dd = d2.data();
        for (int i = 0; i < n; ++i) dd[i] += yy[i] * yy[i];
      }
      const float offset = t.offset;
      const uint8_t code = t.code;
      for (int i = 0; i < n; ++i) {
        const float score = d2[i] + offset;
        if (score < best[i]) {
          best[i] = score;
          best_d2[i] = d2[i];
          best_code[i] = code;
        }
      }
    }
    uint8_t* out = labels->ptr<uint8_t>(r);
    const uint8_t* v = valid.empty() ? nullptr : valid.ptr<uint8_t>(r);
    for (int i = 0; i < n; ++i) {
      uint8_t code = best_d2[i] > reject_d2_ ? static_cast<uint8_t>(kUnclassified) : best_code[i];
      // NaN features (never expected) fall to unclassified too.
      if (!(best[i] < std::numeric_limits<float>::infinity())) code = kUnclassified;
      out[i] = (v != nullptr && v[i] == 0) ? static_cast<uint8_t>(kNodata) : code;
    }
  }
}

ImageClassifier::ImageClassifier(const Model& model)
    : classifier_(model), extractor_(model.features) {}

void ImageClassifier::Classify(const raster::Image& image, double gsd_m, cv::Mat* labels) {
  classifier_.model().CheckCompatible(image.layout, "the image");
  extractor_.Compute(image, gsd_m, &features_);
  classifier_.Classify(features_, image.valid, labels);
}

}  // namespace survey::classify

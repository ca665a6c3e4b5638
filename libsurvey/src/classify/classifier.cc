#include "survey/classify/classifier.h"

#include <Eigen/Cholesky>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "survey/util/error.h"
#include "survey/util/isa.h"

namespace survey::classify {
namespace {

constexpr int kMaxDims = 16;
constexpr int kMaxClasses = 16;  // model entries: classes x mixture components

}  // namespace

// Parameters of all classes, flattened for the row kernels.
struct Classifier::PackedTerms {
  int d = 0, nc = 0;
  float mean[kMaxClasses][kMaxDims];
  float w[kMaxClasses][kMaxDims][kMaxDims];  // lower-triangular whitening
  float offset[kMaxClasses];
  int code[kMaxClasses];
};

void ClassifierOptions::Check() const {
  if (majority_passes < 0 || majority_passes > 3) {
    throw OptionError(StrCat("--majority-passes must be in [0, 3], not ", majority_passes));
  }
}

Classifier::Classifier(const Model& model, const ClassifierOptions& options)
    : model_(model), options_(options) {
  options.Check();
  const int d = model.dims();
  SURVEY_CHECK(d > 0 && d <= kMaxDims) << "feature dimension " << d;
  if (model.classes.empty() || model.classes.size() > kMaxClasses) {
    throw IncompatibleError(StrCat(
        "a model has 1 to ", kMaxClasses, " class entries, this one ", model.classes.size()));
  }
  for (const auto& c : model.classes) {
    Eigen::LLT<Eigen::MatrixXd> llt(c.covariance);
    if (llt.info() != Eigen::Success) {
      throw IncompatibleError(
          StrCat("class ", ClassName(c.code), ": covariance is not positive definite"));
    }
    const Eigen::MatrixXd l = llt.matrixL();
    const Eigen::MatrixXd w =
        l.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(d, d));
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
  auto packed = std::make_shared<PackedTerms>();
  packed->d = d;
  packed->nc = static_cast<int>(terms_.size());
  for (int c = 0; c < packed->nc; ++c) {
    const ClassTerms& t = terms_[c];
    for (int k = 0; k < d; ++k) {
      packed->mean[c][k] = t.mean[k];
      for (int j = 0; j < d; ++j) packed->w[c][k][j] = t.whitening[k * d + j];
    }
    packed->offset[c] = t.offset;
    packed->code[c] = t.code;
  }
  packed_ = std::move(packed);
  reject_d2_ = model.rejection_probability >= 1.0
                   ? std::numeric_limits<float>::infinity()
                   : static_cast<float>(ChiSquareQuantile(d, model.rejection_probability));
}

namespace {

using PackedTerms = Classifier::PackedTerms;

// GCC vector extensions: 8 floats, split into two SSE registers in the
// baseline build and one AVX register in the AVX2 clone; 16 in one AVX-512
// register.
typedef float V8f __attribute__((vector_size(32)));
typedef int V8i __attribute__((vector_size(32)));
typedef float V16f __attribute__((vector_size(64)));
typedef int V16i __attribute__((vector_size(64)));

// Per pixel i of a row: for every class c, d2 = |W_c (x - mu_c)|^2 and the
// score d2 + offset_c; keeps the class of least score and its d2. A vector of
// pixels at a time (every lane the same operations as the scalar loop), D and
// NC compile-time so everything stays in registers; the row tail goes
// through the generic loop.
void ArgminRowGeneric(
    const float* const* x, int begin, int n, const PackedTerms& t, int* best_code, float* best_d2);

// Blocks of VF pixels from `begin` while whole ones fit; returns where they
// stop.
template <int D, int NC, typename VF, typename VI>
inline __attribute__((always_inline)) int ArgminBlocks(
    const float* const* x, int begin, int n, const PackedTerms& t, int* best_code, float* best_d2) {
  constexpr int kLanes = sizeof(VF) / sizeof(float);
  int i = begin;
  for (; i + kLanes <= n; i += kLanes) {
    VF xv[D];
    for (int k = 0; k < D; ++k) std::memcpy(&xv[k], x[k] + i, sizeof(VF));
    VF best = VF{} + 3.0e38f;
    VF bd2 = VF{};
    VI code = VI{} + static_cast<int>(kUnclassified);  // NaN never wins
    for (int c = 0; c < NC; ++c) {
      VF centred[D];
      for (int k = 0; k < D; ++k) centred[k] = xv[k] - t.mean[c][k];
      VF d2 = VF{};
      for (int k = 0; k < D; ++k) {
        VF yk = centred[0] * t.w[c][k][0];
        for (int j = 1; j <= k; ++j) yk += centred[j] * t.w[c][k][j];
        d2 += yk * yk;
      }
      const VF score = d2 + t.offset[c];
      const VI better = score < best;
      best = better ? score : best;
      bd2 = better ? d2 : bd2;
      code = better ? (VI{} + t.code[c]) : code;
    }
    std::memcpy(best_code + i, &code, sizeof(VI));
    std::memcpy(best_d2 + i, &bd2, sizeof(VF));
  }
  return i;
}

// 16 pixels at a time when kWide (the AVX-512 version), then 8.
template <int D, int NC, bool kWide>
inline __attribute__((always_inline)) void ArgminRowT(
    const float* const* x, int n, const PackedTerms& t, int* best_code, float* best_d2) {
  int i = 0;
  if constexpr (kWide) i = ArgminBlocks<D, NC, V16f, V16i>(x, i, n, t, best_code, best_d2);
  i = ArgminBlocks<D, NC, V8f, V8i>(x, i, n, t, best_code, best_d2);
  ArgminRowGeneric(x, i, n, t, best_code, best_d2);
}

// Generic loop, pixels [begin, n): row tails and dimensions without an
// instantiation.
void ArgminRowGeneric(
    const float* const* x, int begin, int n, const PackedTerms& t, int* best_code, float* best_d2) {
  for (int i = begin; i < n; ++i) {
    float best = 3.0e38f, bd2 = 0.0f;
    int code = kUnclassified;  // NaN scores never win a comparison
    for (int c = 0; c < t.nc; ++c) {
      float cv[kMaxDims];
      for (int k = 0; k < t.d; ++k) cv[k] = x[k][i] - t.mean[c][k];
      float d2 = 0.0f;
      for (int k = 0; k < t.d; ++k) {
        float yk = 0.0f;
        for (int j = 0; j <= k; ++j) yk += t.w[c][k][j] * cv[j];
        d2 += yk * yk;
      }
      const float score = d2 + t.offset[c];
      if (score < best) {
        best = score;
        bd2 = d2;
        code = t.code[c];
      }
    }
    best_code[i] = code;
    best_d2[i] = bd2;
  }
}

template <int D, bool kWide>
inline __attribute__((always_inline)) void ArgminRowD(
    const float* const* x, int n, const PackedTerms& t, int* code, float* d2) {
  switch (t.nc) {
    case 2:
      ArgminRowT<D, 2, kWide>(x, n, t, code, d2);
      break;
    case 3:
      ArgminRowT<D, 3, kWide>(x, n, t, code, d2);
      break;
    case 4:
      ArgminRowT<D, 4, kWide>(x, n, t, code, d2);
      break;
    case 6:
      ArgminRowT<D, 6, kWide>(x, n, t, code, d2);
      break;
    case 8:
      ArgminRowT<D, 8, kWide>(x, n, t, code, d2);
      break;
    case 10:
      ArgminRowT<D, 10, kWide>(x, n, t, code, d2);
      break;
    case 12:
      ArgminRowT<D, 12, kWide>(x, n, t, code, d2);
      break;
    default:
      ArgminRowGeneric(x, 0, n, t, code, d2);
  }
}

template <bool kWide>
inline __attribute__((always_inline)) void ArgminRowAny(
    const float* const* x, int n, const PackedTerms& t, int* code, float* d2) {
  switch (t.d) {
    case 4:
      ArgminRowD<4, kWide>(x, n, t, code, d2);
      break;
    case 5:
      ArgminRowD<5, kWide>(x, n, t, code, d2);
      break;
    case 6:
      ArgminRowD<6, kWide>(x, n, t, code, d2);
      break;
    case 7:
      ArgminRowD<7, kWide>(x, n, t, code, d2);
      break;
    case 8:
      ArgminRowD<8, kWide>(x, n, t, code, d2);
      break;
    case 9:
      ArgminRowD<9, kWide>(x, n, t, code, d2);
      break;
    default:
      ArgminRowGeneric(x, 0, n, t, code, d2);
  }
}

// Versions for AVX-512, AVX2+FMA and baseline, chosen by ActiveIsa() (only
// the AVX-512 one has the 16-pixel blocks).
#if SURVEY_X86_64
SURVEY_TARGET_AVX512 void ArgminRowAvx512(
    const float* const* x, int n, const PackedTerms& t, int* code, float* d2) {
  ArgminRowAny<true>(x, n, t, code, d2);
}
SURVEY_TARGET_AVX2 void ArgminRowAvx2(
    const float* const* x, int n, const PackedTerms& t, int* code, float* d2) {
  ArgminRowAny<false>(x, n, t, code, d2);
}
#endif
void ArgminRowBaseline(const float* const* x, int n, const PackedTerms& t, int* code, float* d2) {
  ArgminRowAny<false>(x, n, t, code, d2);
}

void ArgminRow(const float* const* x, int n, const PackedTerms& t, int* code, float* d2) {
  SURVEY_ISA_PICK(ArgminRow)(x, n, t, code, d2);
}

// labels[i] = code[i] if d2[i] <= reject, else kUnclassified (also for NaN
// distances, never expected: they fail the comparison).
SURVEY_X86_64_CLONES void DecideRow(const int* __restrict code,
                                    const float* __restrict d2,
                                    float reject,
                                    int n,
                                    uint8_t* __restrict labels) {
  for (int i = 0; i < n; ++i) {
    labels[i] =
        d2[i] <= reject ? static_cast<uint8_t>(code[i]) : static_cast<uint8_t>(kUnclassified);
  }
}

// Pixel x of one majority-filter row (rows a, b, c, b the centre): the code
// held by at least 5 of the 3x3 neighbourhood, or the pixel's own.
inline uint8_t MajorityVote(const uint8_t* a, const uint8_t* b, const uint8_t* c, int x) {
  const uint8_t v[9] = {
      a[x - 1], a[x], a[x + 1], b[x - 1], b[x], b[x + 1], c[x - 1], c[x], c[x + 1]};
  for (int i = 0; i < 9; ++i) {
    int count = 0;
    for (int j = 0; j < 9; ++j) count += v[j] == v[i];
    if (count >= 5) return v[i];
  }
  return b[x];
}

typedef uint8_t V32u __attribute__((vector_size(32)));
typedef int8_t V32s __attribute__((vector_size(32)));

inline __attribute__((always_inline)) void Sort2(V32u& p, V32u& q) {
  const V32u lo = p < q ? p : q;
  q = p < q ? q : p;
  p = lo;
}

// MajorityVote of 32 consecutive pixels from x. A code held by 5 of the 9 is
// their median, so the median (Devillard's 19-exchange network) and the
// count of its copies give the vote without looking for candidates. The
// vote goes to out[0, 32): clang refuses a 32-byte vector return in the
// baseline clone (an ABI change without AVX), even inlined.
inline __attribute__((always_inline)) void MajorityVote32(
    const uint8_t* a, const uint8_t* b, const uint8_t* c, int x, uint8_t* out) {
  V32u p[9];
  const uint8_t* rows[3] = {a, b, c};
  for (int i = 0; i < 9; ++i) std::memcpy(&p[i], rows[i / 3] + x + i % 3 - 1, 32);
  const V32u centre = p[4];
  V32u s[9];
  for (int i = 0; i < 9; ++i) s[i] = p[i];
  // clang-format off
  constexpr int kNet[19][2] = {{1, 2}, {4, 5}, {7, 8},  {0, 1}, {3, 4}, {6, 7},
                               {1, 2}, {4, 5}, {7, 8},  {0, 3}, {5, 8}, {4, 7},
                               {3, 6}, {1, 4}, {2, 5},  {4, 7}, {4, 2}, {6, 4},
                               {4, 2}};
  // clang-format on
  for (const auto& e : kNet) Sort2(s[e[0]], s[e[1]]);
  const V32u median = s[4];
  V32s count = V32s{};
  for (int i = 0; i < 9; ++i) count -= (V32s)(p[i] == median);  // true is -1
  const V32u vote = count >= 5 ? median : centre;
  std::memcpy(out, &vote, 32);
}

// Columns [1, w - 1) of one majority-filter row into out. Pixels agreeing
// with their 4-neighbours keep their code (a majority of 5 needs them); 32
// of them are checked at a time, and blocks with others are voted at once
// (MajorityVote32). The last block overlaps the one before (the rows are
// read only); rows under 34 pixels go one pixel at a time.
SURVEY_X86_64_CLONES void MajorityRow(
    const uint8_t* a, const uint8_t* b, const uint8_t* c, int w, uint8_t* out) {
  typedef uint64_t V4u __attribute__((vector_size(32)));
  if (w < 34) {
    for (int x = 1; x + 1 < w; ++x) out[x] = MajorityVote(a, b, c, x);
    return;
  }
  for (int x = 1; x + 1 < w; x += 32) {
    x = std::min(x, w - 33);
    V32u up, mid, down, left, right;
    std::memcpy(&up, a + x, 32);
    std::memcpy(&mid, b + x, 32);
    std::memcpy(&down, c + x, 32);
    std::memcpy(&left, b + x - 1, 32);
    std::memcpy(&right, b + x + 1, 32);
    const V32u same = (up == mid) & (down == mid) & (left == mid) & (right == mid);
    V4u words;
    std::memcpy(&words, &same, 32);
    if ((words[0] & words[1] & words[2] & words[3]) == ~uint64_t{0}) continue;
    MajorityVote32(a, b, c, x, out + x);
  }
}

}  // namespace

void Classifier::Classify(const FeatureStack& features, const cv::Mat& valid, cv::Mat* labels) {
  const int d = model_.dims();
  SURVEY_CHECK(features.size() == d)
      << "feature stack has " << features.size() << " planes, model " << d;
  const cv::Size size = features.planes[0].size();
  SURVEY_CHECK(valid.empty() || (valid.size() == size && valid.type() == CV_8UC1));
  labels->create(size, CV_8UC1);
  const PackedTerms& packed = *packed_;
  const int w = size.width;
  std::vector<int> best_code(w);
  std::vector<float> best_d2(w);
  std::vector<float> gathered(static_cast<size_t>(d) * w);
  std::vector<int> where(w);
  const float* x[kMaxDims];
  const float* g[kMaxDims];
  for (int k = 0; k < d; ++k) g[k] = gathered.data() + static_cast<size_t>(k) * w;
  auto decide = [&](int i) -> uint8_t {
    // NaN distances (never expected) fail the comparison: unclassified.
    return best_d2[i] <= reject_d2_ ? static_cast<uint8_t>(best_code[i])
                                    : static_cast<uint8_t>(kUnclassified);
  };
  // Classifies the listed pixels (columns where[0..m)) of full-resolution row r.
  auto classify_listed = [&](int r, int m, uint8_t* out) {
    if (m == 0) return;
    for (int k = 0; k < d; ++k) {
      const float* __restrict src = features.planes[k].ptr<float>(r);
      float* __restrict dst = gathered.data() + static_cast<size_t>(k) * w;
      for (int j = 0; j < m; ++j) dst[j] = src[where[j]];
    }
    ArgminRow(g, m, packed, best_code.data(), best_d2.data());
    for (int j = 0; j < m; ++j) out[where[j]] = decide(j);
  };

  if (!options_.coarse_to_fine || w < 8 || size.height < 8) {
    for (int r = 0; r < size.height; ++r) {
      for (int k = 0; k < d; ++k) x[k] = features.planes[k].ptr<float>(r);
      ClassifyRow(x, w, labels->ptr<uint8_t>(r));
    }
  } else {
    // Coarse pass on the even pixels, written straight into the labels.
    const int wc = (w + 1) / 2, hc = (size.height + 1) / 2;
    coarse_.create(hc, wc, CV_8UC1);
    for (int j = 0; j < wc; ++j) where[j] = 2 * j;
    for (int rc = 0; rc < hc; ++rc) {
      uint8_t* out = labels->ptr<uint8_t>(2 * rc);
      classify_listed(2 * rc, wc, out);
      uint8_t* c = coarse_.ptr<uint8_t>(rc);
      for (int j = 0; j < wc; ++j) c[j] = out[2 * j];
    }
    // A coarse sample whose 3x3 coarse neighbourhood holds one label is
    // interior: the full-resolution pixels it stands for take its label.
    // Everything else (class borders) is classified exactly.
    cv::erode(coarse_, coarse_min_, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    cv::dilate(coarse_, coarse_max_, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    for (int r = 0; r < size.height; ++r) {
      const int rc = r / 2;
      const uint8_t* c = coarse_.ptr<uint8_t>(rc);
      const uint8_t* lo = coarse_min_.ptr<uint8_t>(rc);
      const uint8_t* hi = coarse_max_.ptr<uint8_t>(rc);
      uint8_t* out = labels->ptr<uint8_t>(r);
      int m = 0;
      const bool even_row = (r & 1) == 0;
      for (int i = 0; i < w; ++i) {
        const int ic = i / 2;
        if (lo[ic] == hi[ic]) {
          out[i] = c[ic];
        } else if (!(even_row && (i & 1) == 0)) {
          where[m++] = i;  // even samples are already exact
        }
      }
      classify_listed(r, m, out);
    }
  }
  Finish(valid, labels);
}

void Classifier::ClassifyRow(const float* const* x, int width, uint8_t* labels) {
  best_code_.resize(width);
  best_d2_.resize(width);
  ArgminRow(x, width, *packed_, best_code_.data(), best_d2_.data());
  DecideRow(best_code_.data(), best_d2_.data(), reject_d2_, width, labels);
}

void Classifier::Finish(const cv::Mat& valid, cv::Mat* labels) {
  if (!valid.empty()) labels->setTo(static_cast<uint8_t>(kNodata), valid == 0);
  for (int p = 0; p < options_.majority_passes; ++p) MajorityFilter3x3(labels, &majority_);
  if (options_.majority_passes > 0 && !valid.empty()) {
    labels->setTo(static_cast<uint8_t>(kNodata), valid == 0);
  }
}

void MajorityFilter3x3(cv::Mat* labels, cv::Mat* scratch) {
  SURVEY_CHECK(labels->type() == CV_8UC1);
  const int w = labels->cols, h = labels->rows;
  labels->copyTo(*scratch);
  for (int y = 1; y + 1 < h; ++y) {
    MajorityRow(scratch->ptr<uint8_t>(y - 1),
                scratch->ptr<uint8_t>(y),
                scratch->ptr<uint8_t>(y + 1),
                w,
                labels->ptr<uint8_t>(y));
  }
}

ImageClassifier::ImageClassifier(const Model& model, const ClassifierOptions& options)
    : classifier_(model, options), extractor_(model.features) {}

void ImageClassifier::Classify(const raster::Image& image, double gsd_m, cv::Mat* labels) {
  classifier_.model().CheckCompatible(image.layout, "the image");
  features_current_ = false;
  if (classifier_.options().coarse_to_fine) {
    // Needs random access to the features: whole planes.
    extractor_.Compute(image, gsd_m, &features_);
    features_current_ = true;
    classifier_.Classify(features_, image.valid, labels);
    return;
  }
  extractor_.Prepare(image, gsd_m);
  const int d = static_cast<int>(extractor_.names().size());
  SURVEY_CHECK(d == classifier_.model().dims())
      << "features give " << d << " values, the model " << classifier_.model().dims();
  SURVEY_CHECK(image.valid.empty() ||
               (image.valid.size() == extractor_.size() && image.valid.type() == CV_8UC1));
  const cv::Size size = extractor_.size();
  rows_.resize(static_cast<size_t>(d) * size.width);
  float* x[kMaxDims];
  for (int k = 0; k < d; ++k) x[k] = rows_.data() + static_cast<size_t>(k) * size.width;
  labels->create(size, CV_8UC1);
  for (int r = 0; r < size.height; ++r) {
    extractor_.ComputeRow(r, x);
    classifier_.ClassifyRow(x, size.width, labels->ptr<uint8_t>(r));
  }
  classifier_.Finish(image.valid, labels);
}

const FeatureStack& ImageClassifier::last_features() const {
  if (!features_current_) {
    extractor_.ComputePlanes(&features_);
    features_current_ = true;
  }
  return features_;
}

}  // namespace survey::classify

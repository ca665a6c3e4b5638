#include "survey/classify/training.h"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <random>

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

// One Gaussian of a mixture over the rows of a sample matrix.
struct Component {
  double weight = 0.0;
  Eigen::VectorXd mean;
  Eigen::MatrixXd covariance;
};

// Fits a K-component Gaussian mixture to the rows of x (n x m) by EM with
// full covariances, regularised as the single Gaussians are. Start: k-means
// (k-means++ seeding, fixed seeds, so deterministic) on the colour columns
// `init_cols` only, standardised and clipped at 3 sd: materials differ in
// colour, and the texture features' outliers at class borders would
// otherwise take the seeds. Three starts; the one of highest likelihood is
// kept. EM stops when the mean log-likelihood gains less than 1e-6 or after
// 200 iterations; components under 1% weight are dropped on the way.
std::vector<Component> FitMixture(const Eigen::MatrixXd& x,
                                  int k,
                                  double ridge_relative,
                                  const std::vector<int>& init_cols) {
  const int64_t n = x.rows();
  const int m = static_cast<int>(x.cols());
  Eigen::MatrixXd z(n, static_cast<Eigen::Index>(init_cols.size()));
  for (size_t j = 0; j < init_cols.size(); ++j) {
    const Eigen::VectorXd col = x.col(init_cols[j]);
    const double mu = col.mean();
    const double sd =
        std::max(1e-9, std::sqrt((col.array() - mu).square().sum() / std::max<int64_t>(1, n - 1)));
    z.col(static_cast<Eigen::Index>(j)) = ((col.array() - mu) / sd).max(-3.0).min(3.0);
  }
  std::vector<Component> best;
  double best_ll = -std::numeric_limits<double>::infinity();
  for (uint64_t start = 0; start < 3; ++start) {
    std::mt19937_64 rng(20261214 + start);
    Eigen::MatrixXd centres(k, z.cols());
    Eigen::VectorXd d2 = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
    centres.row(0) = z.row(static_cast<Eigen::Index>(rng() % static_cast<uint64_t>(n)));
    for (int c = 1; c < k; ++c) {
      d2 = d2.cwiseMin((z.rowwise() - centres.row(c - 1)).rowwise().squaredNorm());
      std::uniform_real_distribution<double> pick(0.0, d2.sum());
      double target = pick(rng);
      Eigen::Index chosen = n - 1;
      for (Eigen::Index i = 0; i < n; ++i) {
        target -= d2[i];
        if (target <= 0.0) {
          chosen = i;
          break;
        }
      }
      centres.row(c) = z.row(chosen);
    }
    std::vector<int> assign(static_cast<size_t>(n), 0);
    for (int it = 0; it < 30; ++it) {
      for (Eigen::Index i = 0; i < n; ++i) {
        Eigen::Index nearest = 0;
        (centres.rowwise() - z.row(i)).rowwise().squaredNorm().minCoeff(&nearest);
        assign[i] = static_cast<int>(nearest);
      }
      Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(k, z.cols());
      Eigen::VectorXd count = Eigen::VectorXd::Zero(k);
      for (Eigen::Index i = 0; i < n; ++i) {
        sum.row(assign[i]) += z.row(i);
        count[assign[i]] += 1.0;
      }
      for (int c = 0; c < k; ++c) {
        if (count[c] > 0) centres.row(c) = sum.row(c) / count[c];
      }
    }
    // Responsibilities from the hard assignment, then EM.
    Eigen::MatrixXd resp = Eigen::MatrixXd::Zero(n, k);
    for (Eigen::Index i = 0; i < n; ++i) resp(i, assign[i]) = 1.0;
    std::vector<Component> comps;
    double ll = -std::numeric_limits<double>::infinity();
    for (int it = 0; it < 200; ++it) {
      // M step.
      comps.clear();
      for (int c = 0; c < resp.cols(); ++c) {
        const double nk = resp.col(c).sum();
        if (nk < std::max(0.01 * static_cast<double>(n), 2.0 * m)) continue;
        Component comp;
        comp.weight = nk / static_cast<double>(n);
        comp.mean = (x.transpose() * resp.col(c)) / nk;
        const Eigen::MatrixXd centred = x.rowwise() - comp.mean.transpose();
        comp.covariance =
            (centred.transpose() * (centred.array().colwise() * resp.col(c).array()).matrix()) / nk;
        Regularise(&comp.covariance, ridge_relative);
        comps.push_back(std::move(comp));
      }
      // E step: log N(x; mu, Sigma) + log w per component, normalised per row.
      const int kc = static_cast<int>(comps.size());
      Eigen::MatrixXd logp(n, kc);
      for (int c = 0; c < kc; ++c) {
        const Eigen::LLT<Eigen::MatrixXd> llt(comps[c].covariance);
        const Eigen::MatrixXd l = llt.matrixL();
        double log_det = 0.0;
        for (int i = 0; i < m; ++i) log_det += 2.0 * std::log(l(i, i));
        const Eigen::MatrixXd centred = (x.rowwise() - comps[c].mean.transpose()).transpose();
        const Eigen::MatrixXd white = l.triangularView<Eigen::Lower>().solve(centred);
        logp.col(c) =
            (-0.5 * (white.colwise().squaredNorm().array() + log_det + m * std::log(2.0 * M_PI)) +
             std::log(comps[c].weight))
                .transpose();
      }
      const Eigen::VectorXd row_max = logp.rowwise().maxCoeff();
      const Eigen::MatrixXd e = (logp.colwise() - row_max).array().exp();
      const Eigen::VectorXd row_sum = e.rowwise().sum();
      resp = e.array().colwise() / row_sum.array();
      const double next = (row_max.array() + row_sum.array().log()).mean();
      const bool done = kc == 1 || next - ll < 1e-6;
      ll = next;
      if (done) break;
    }
    if (ll > best_ll) {
      best_ll = ll;
      best = std::move(comps);
    }
  }
  return best;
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
  if (components < 1 || components > 4) {
    throw OptionError(StrCat("components must be in [1, 4], got ", components));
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
  // The samples themselves, for mixtures only (float: 28 bytes per sample).
  std::vector<float> samples[kNumClasses];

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
        if (options.components > 1) {
          for (int f = 0; f < d; ++f) samples[k].push_back(static_cast<float>(x[f]));
        }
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
  // The colour features (not variance or Gabor), where mixtures start.
  std::vector<int> colour_cols;
  for (int f = 0; f < ni; ++f) {
    if (model.feature_names[f].rfind("log_var", 0) != 0) colour_cols.push_back(f);
  }
  const Eigen::VectorXd pooled_mean = pooled.Mean();
  Eigen::MatrixXd pooled_cov = pooled.Covariance();
  for (int k = 0; k < kNumClasses; ++k) {
    if (acc[k].n == 0) continue;
    const double prior = options.uniform_priors
                             ? 1.0 / trained
                             : static_cast<double>(acc[k].n) / static_cast<double>(total);
    // Road on intensity only (model.h): its frequency block is the pooled one.
    const bool block_diagonal = kClasses[k] == kRoad && !options.road_uses_frequency && ni < d;
    const int fitted = block_diagonal ? ni : d;
    std::vector<Component> comps;
    // Each component needs five times the samples a class needs (the
    // swimming-pool water of the default model stays one Gaussian).
    const int k_max = static_cast<int>(std::max<int64_t>(
        1,
        std::min<int64_t>(options.components, acc[k].n / std::max<int64_t>(1, 5 * min_samples))));
    if (k_max > 1) {
      const Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
          all(samples[k].data(), acc[k].n, d);
      const Eigen::MatrixXd xs = all.leftCols(fitted).cast<double>();
      comps = FitMixture(xs, k_max, options.ridge_relative, colour_cols);
    } else {
      Component one;  // regularised below, as a whole
      one.weight = 1.0;
      one.mean = acc[k].Mean().head(fitted);
      one.covariance = acc[k].Covariance().topLeftCorner(fitted, fitted);
      comps.push_back(std::move(one));
    }
    for (const Component& comp : comps) {
      ClassModel c;
      c.code = kClasses[k];
      c.sample_count = std::llround(comp.weight * static_cast<double>(acc[k].n));
      c.prior = prior * comp.weight;
      c.mean = Eigen::VectorXd::Zero(d);
      c.covariance = Eigen::MatrixXd::Zero(d, d);
      c.mean.head(fitted) = comp.mean;
      c.covariance.topLeftCorner(fitted, fitted) = comp.covariance;
      if (fitted < d) {
        const int nf = d - ni;
        c.mean.tail(nf) = pooled_mean.tail(nf);
        c.covariance.bottomRightCorner(nf, nf) = pooled_cov.bottomRightCorner(nf, nf);
      }
      // A mixture's components were regularised by EM (their own block),
      // also when EM kept only one of them.
      if (k_max == 1) {
        Regularise(&c.covariance, options.ridge_relative);
      } else if (fitted < d) {
        Eigen::MatrixXd block = c.covariance.bottomRightCorner(d - ni, d - ni);
        Regularise(&block, options.ridge_relative);
        c.covariance.bottomRightCorner(d - ni, d - ni) = block;
      }
      model.classes.push_back(c);
      if (report) report->samples.emplace_back(c.code, c.sample_count);
    }
  }
  if (report) {
    for (int k = 0; k < kNumClasses; ++k) {
      report->labelled_pixels.emplace_back(kClasses[k], acc[k].labelled);
    }
  }
  for (const auto& ti : images) {
    model.training_sources.push_back(ti.source);
    model.radiometry.images.push_back(MeasureRadiometry(ti.image, ti.source));
  }
  return model;
}

}  // namespace survey::classify

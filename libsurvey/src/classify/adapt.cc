#include "survey/classify/adapt.h"

#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "survey/classify/features.h"
#include "survey/util/error.h"

namespace survey::classify {
namespace {

// An entry's Gaussian ready for log-densities.
struct Terms {
  Eigen::MatrixXd l;  // Cholesky factor of the covariance
  double log_det = 0.0;
  double log_w = 0.0;
};

bool MakeTerms(const ClassModel& c, Terms* t) {
  const Eigen::LLT<Eigen::MatrixXd> llt(c.covariance);
  if (llt.info() != Eigen::Success || !(c.prior > 0.0)) return false;
  t->l = llt.matrixL();
  t->log_det = 2.0 * t->l.diagonal().array().log().sum();
  t->log_w = std::log(c.prior);
  return std::isfinite(t->log_det);
}

// Squared Mahalanobis distances of the sample rows to an entry (n).
Eigen::VectorXd SquaredDistances(const Eigen::MatrixXd& x,
                                 const Eigen::VectorXd& mean,
                                 const Terms& t) {
  const Eigen::MatrixXd centred = (x.rowwise() - mean.transpose()).transpose();
  return t.l.triangularView<Eigen::Lower>().solve(centred).colwise().squaredNorm().transpose();
}

// Per sample and entry: d^2 (n x K), or false if an entry is degenerate.
bool AllDistances(const std::vector<ClassModel>& entries,
                  const Eigen::MatrixXd& x,
                  Eigen::MatrixXd* d2,
                  std::vector<Terms>* terms) {
  terms->assign(entries.size(), Terms());
  d2->resize(x.rows(), static_cast<Eigen::Index>(entries.size()));
  for (size_t k = 0; k < entries.size(); ++k) {
    if (!MakeTerms(entries[k], &(*terms)[k])) return false;
    d2->col(static_cast<Eigen::Index>(k)) = SquaredDistances(x, entries[k].mean, (*terms)[k]);
  }
  return true;
}

double Median(std::vector<double>* v) {
  if (v->empty()) return 0.0;
  std::nth_element(v->begin(), v->begin() + v->size() / 2, v->end());
  return (*v)[v->size() / 2];
}

// Symmetric separation of two entries: Mahalanobis distance of their means
// under the average covariance.
double Separation(const ClassModel& a, const ClassModel& b) {
  const Eigen::MatrixXd s = 0.5 * (a.covariance + b.covariance);
  const Eigen::VectorXd d = a.mean - b.mean;
  return std::sqrt(std::max(0.0, d.dot(s.ldlt().solve(d))));
}

// Mahalanobis length of `delta` under the covariance with Cholesky factor l.
double MahalanobisLength(const Eigen::MatrixXd& l, const Eigen::VectorXd& delta) {
  return l.triangularView<Eigen::Lower>().solve(delta).norm();
}

std::vector<ClassCode> CodesOf(const Model& m) {
  std::vector<ClassCode> codes;
  for (const auto& c : m.classes) {
    if (std::find(codes.begin(), codes.end(), c.code) == codes.end()) codes.push_back(c.code);
  }
  return codes;
}

// Each class's total prior stays within a factor `ratio` of the given
// model's (its entries scaled together), then all are renormalised: the
// prior's positive feedback (less mass, lower prior, less mass) is what
// lets one class empty another.
void BoundClassPriors(const std::vector<ClassModel>& prior,
                      double ratio,
                      std::vector<ClassModel>* entries) {
  for (int pass = 0; pass < 3; ++pass) {
    for (size_t k = 0; k < prior.size(); ++k) {
      const ClassCode code = prior[k].code;
      bool first = true;
      for (size_t j = 0; j < k; ++j) first &= prior[j].code != code;
      if (!first) continue;
      double p0 = 0.0, p = 0.0;
      for (size_t j = 0; j < prior.size(); ++j) {
        if (prior[j].code != code) continue;
        p0 += prior[j].prior;
        p += (*entries)[j].prior;
      }
      const double bounded = std::clamp(p, p0 / ratio, p0 * ratio);
      if (p > 0.0 && bounded != p) {
        for (size_t j = 0; j < prior.size(); ++j) {
          if (prior[j].code == code) (*entries)[j].prior *= bounded / p;
        }
      }
    }
    double sum = 0.0;
    for (const auto& e : *entries) sum += e.prior;
    for (auto& e : *entries) e.prior /= sum;
  }
}

}  // namespace

void AdaptOptions::Check() const {
  if (!(relevance > 0.0 && relevance <= 1.0)) {
    throw OptionError(StrCat("adaptation relevance must be in (0, 1], got ", relevance));
  }
  if (max_iterations < 1 || max_iterations > 200) {
    throw OptionError(StrCat("adaptation iterations must be in [1, 200], got ", max_iterations));
  }
  if (!(tolerance > 0.0 && tolerance < 1.0)) {
    throw OptionError("adaptation tolerance must be in (0, 1)");
  }
  if (!(max_shift > 0.0 && max_shift <= 100.0)) {
    throw OptionError(StrCat("adaptation max shift must be in (0, 100], got ", max_shift));
  }
  if (!(max_variance_ratio >= 1.0 && max_variance_ratio <= 100.0)) {
    throw OptionError("adaptation max variance ratio must be in [1, 100]");
  }
  if (!(max_prior_ratio >= 1.0 && max_prior_ratio <= 1000.0)) {
    throw OptionError("adaptation max prior ratio must be in [1, 1000]");
  }
  if (!(min_class_mass >= 0.0 && min_class_mass < 0.5)) {
    throw OptionError("adaptation min class mass must be in [0, 0.5)");
  }
  if (!(min_separation >= 0.0 && min_separation <= 10.0)) {
    throw OptionError("adaptation min separation must be in [0, 10]");
  }
  if (max_samples < 1000 || max_samples > 10000000) {
    throw OptionError(StrCat("adaptation samples must be in [1000, 1e7], got ", max_samples));
  }
}

void SampleFeatures(const Model& model,
                    const raster::Image& image,
                    double gsd_m,
                    int64_t max_samples,
                    AdaptSample* sample,
                    const cv::Mat& allowed) {
  SURVEY_CHECK(sample != nullptr && max_samples > 0);
  const int d = model.dims();
  SURVEY_CHECK(sample->x.rows() == 0 || sample->x.cols() == d);
  const int w = image.width(), h = image.height();
  if (w == 0 || h == 0) return;
  const bool labelled = !allowed.empty();
  SURVEY_CHECK(!labelled || (allowed.type() == CV_8UC1 && allowed.size() == image.colour.size()));
  // Rows sampled before without sets may take any class.
  if (labelled && sample->allowed.empty()) sample->allowed.assign(sample->x.rows(), kAnyClass);
  cv::Mat usable;
  if (labelled) {
    usable = allowed != 0;
    if (!image.valid.empty()) usable &= image.valid;
  }
  const cv::Mat& mask = labelled ? usable : image.valid;
  const int64_t valid = mask.empty() ? static_cast<int64_t>(w) * h : cv::countNonZero(mask);
  if (valid == 0) return;
  // A square grid of step s with about valid / s^2 <= max_samples points.
  const int step = std::max(1,
                            static_cast<int>(std::ceil(std::sqrt(
                                static_cast<double>(valid) / static_cast<double>(max_samples)))));
  FeatureExtractor extractor(model.features);
  extractor.Prepare(image, gsd_m);
  SURVEY_CHECK(extractor.names() == model.feature_names)
      << "image features do not match the model's";
  std::vector<float> rows(static_cast<size_t>(d) * w);
  std::vector<float*> dst(d);
  for (int k = 0; k < d; ++k) dst[k] = rows.data() + static_cast<size_t>(k) * w;
  std::vector<double> values;
  for (int r = step / 2; r < h; r += step) {
    const uint8_t* ok = mask.empty() ? nullptr : mask.ptr<uint8_t>(r);
    bool any = false;
    for (int c = step / 2; c < w && !any; c += step) any = !ok || ok[c];
    if (!any) continue;
    extractor.ComputeRow(r, dst.data());
    const uint8_t* set = labelled ? allowed.ptr<uint8_t>(r) : nullptr;
    for (int c = step / 2; c < w; c += step) {
      if (ok && !ok[c]) continue;
      for (int k = 0; k < d; ++k) values.push_back(dst[k][c]);
      if (set) sample->allowed.push_back(set[c]);
    }
  }
  const Eigen::Index added = static_cast<Eigen::Index>(values.size() / d);
  const Eigen::Index before = sample->x.rows();
  Eigen::MatrixXd x(before + added, d);
  if (before > 0) x.topRows(before) = sample->x;
  x.bottomRows(added) =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          values.data(), added, d);
  sample->x = std::move(x);
  if (!sample->allowed.empty()) sample->allowed.resize(sample->x.rows(), kAnyClass);
}

const ClassDomain* DomainReport::Find(ClassCode code) const {
  for (const auto& c : classes) {
    if (c.code == code) return &c;
  }
  return nullptr;
}

double DomainReport::WorstRatio() const {
  double worst = 0.0;
  for (const auto& c : classes) {
    if (c.mass >= 0.01) worst = std::max(worst, c.domain_ratio);
  }
  return worst;
}

void DomainReport::WriteJson(JsonWriter* json) const {
  json->BeginObject();
  json->Key("samples").Int(samples).Key("rejected_fraction").Double(rejected, 4);
  json->Key("classes").BeginObject();
  for (const auto& c : classes) {
    json->Key(ClassName(c.code)).BeginObject();
    json->Key("fraction").Double(c.mass, 4);
    json->Key("median_d2").Double(c.median_d2, 4);
    json->Key("domain_ratio").Double(c.domain_ratio, 4);
    json->EndObject();
  }
  json->EndObject();
  json->EndObject();
}

std::string DomainReport::Summary() const {
  std::string s;
  for (const auto& c : classes) {
    if (!s.empty()) s += ", ";
    char buf[96];
    std::snprintf(
        buf, sizeof(buf), "%s %.1f%% (x%.1f)", ClassName(c.code), 100.0 * c.mass, c.domain_ratio);
    s += buf;
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), ", rejected %.1f%%", 100.0 * rejected);
  return s + buf;
}

DomainReport DiagnoseDomain(const Model& model, const AdaptSample& sample) {
  DomainReport report;
  report.samples = sample.rows();
  const std::vector<ClassCode> codes = CodesOf(model);
  std::vector<std::vector<double>> d2_of(codes.size());
  Eigen::MatrixXd d2;
  std::vector<Terms> terms;
  const bool ok = sample.rows() > 0 && AllDistances(model.classes, sample.x, &d2, &terms);
  const double reject = model.rejection_probability < 1.0
                            ? ChiSquareQuantile(model.dims(), model.rejection_probability)
                            : std::numeric_limits<double>::infinity();
  int64_t rejected = 0;
  if (ok) {
    for (Eigen::Index i = 0; i < d2.rows(); ++i) {
      // The classifier's rule: argmin d^2 + log det - 2 log P.
      Eigen::Index best = 0;
      double best_score = std::numeric_limits<double>::infinity();
      for (Eigen::Index k = 0; k < d2.cols(); ++k) {
        const double score = d2(i, k) + terms[k].log_det - 2.0 * terms[k].log_w;
        if (score < best_score) {
          best_score = score;
          best = k;
        }
      }
      rejected += d2(i, best) > reject;
      const size_t ci =
          std::find(codes.begin(), codes.end(), model.classes[best].code) - codes.begin();
      d2_of[ci].push_back(d2(i, best));
    }
  }
  const double chi2_median = ChiSquareQuantile(model.dims(), 0.5);
  for (size_t ci = 0; ci < codes.size(); ++ci) {
    ClassDomain c;
    c.code = codes[ci];
    c.mass = report.samples > 0 ? static_cast<double>(d2_of[ci].size()) / report.samples : 0.0;
    c.median_d2 = Median(&d2_of[ci]);
    c.domain_ratio = c.median_d2 / chi2_median;
    report.classes.push_back(c);
  }
  report.rejected = report.samples > 0 ? static_cast<double>(rejected) / report.samples : 0.0;
  return report;
}

void AdaptReport::WriteJson(JsonWriter* json) const {
  json->BeginObject();
  json->Key("applied").Bool(applied).Key("converged").Bool(converged);
  json->Key("iterations").Int(iterations).Key("samples").Int(samples);
  json->Key("log_likelihood_before").Double(log_likelihood_before, 6);
  json->Key("log_likelihood_after").Double(log_likelihood_after, 6);
  json->Key("warning").String(warning);
  json->Key("classes").BeginObject();
  for (const auto& c : classes) {
    json->Key(ClassName(c.code)).BeginObject();
    json->Key("fraction_before").Double(c.mass_before, 4);
    json->Key("fraction_after").Double(c.mass_after, 4);
    json->Key("prior_before").Double(c.prior_before, 4);
    json->Key("prior_after").Double(c.prior_after, 4);
    json->Key("shift_mahalanobis").Double(c.shift, 4);
    json->Key("clamped").Bool(c.clamped);
    json->EndObject();
  }
  json->EndObject();
  json->Key("domain_before");
  domain_before.WriteJson(json);
  json->Key("domain_after");
  domain_after.WriteJson(json);
  json->EndObject();
}

std::string AdaptReport::Summary() const {
  std::string s = StrCat(applied ? "adapted" : "not adapted",
                         " (",
                         iterations,
                         " EM iterations",
                         converged ? ", converged" : ", not converged",
                         ", ",
                         samples,
                         " samples):");
  for (const auto& c : classes) {
    char buf[128];
    std::snprintf(buf,
                  sizeof(buf),
                  " %s %.1f%%->%.1f%% shift %.2f%s;",
                  ClassName(c.code),
                  100.0 * c.mass_before,
                  100.0 * c.mass_after,
                  c.shift,
                  c.clamped ? " (bounded)" : "");
    s += buf;
  }
  if (!s.empty() && s.back() == ';') s.pop_back();
  return s;
}

namespace {

// The rows of `sample` that may belong to some entry of `model`, and per
// row and entry whether it may (an n x K 0/1 matrix; empty when every row
// may take every entry).
AdaptSample UsableRows(const Model& model, const AdaptSample& sample, Eigen::MatrixXd* allowed) {
  allowed->resize(0, 0);
  if (sample.allowed.empty()) return sample;
  SURVEY_CHECK(static_cast<Eigen::Index>(sample.allowed.size()) == sample.x.rows());
  uint8_t present = 0;
  for (const auto& c : model.classes) present |= ClassBit(c.code);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < sample.x.rows(); ++i) {
    if (sample.allowed[i] & present) keep.push_back(i);
  }
  AdaptSample out;
  out.x.resize(static_cast<Eigen::Index>(keep.size()), sample.x.cols());
  allowed->resize(static_cast<Eigen::Index>(keep.size()),
                  static_cast<Eigen::Index>(model.classes.size()));
  for (size_t j = 0; j < keep.size(); ++j) {
    const Eigen::Index i = keep[j];
    out.x.row(static_cast<Eigen::Index>(j)) = sample.x.row(i);
    out.allowed.push_back(sample.allowed[i]);
    for (size_t k = 0; k < model.classes.size(); ++k) {
      (*allowed)(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(k)) =
          (sample.allowed[i] & ClassBit(model.classes[k].code)) ? 1.0 : 0.0;
    }
  }
  return out;
}

}  // namespace

Model Adapt(const Model& model,
            const AdaptSample& sample_in,
            const AdaptOptions& options_in,
            AdaptReport* report) {
  const AdaptOptions& options = options_in;
  options.Check();
  Eigen::MatrixXd allowed;  // n x K, or empty: no constraint
  const AdaptSample sample = UsableRows(model, sample_in, &allowed);
  AdaptReport local;
  AdaptReport& rep = report ? *report : local;
  rep = AdaptReport();
  rep.samples = sample.rows();
  const int d = model.dims();
  const Eigen::Index n = sample.rows();
  const std::vector<ClassModel>& prior = model.classes;
  const size_t kn = prior.size();
  const std::vector<ClassCode> codes = CodesOf(model);
  rep.domain_before = DiagnoseDomain(model, sample);
  auto fill_classes = [&](const Model& adapted,
                          const std::vector<double>& shift,
                          const std::vector<uint8_t>& clamped) {
    rep.classes.clear();
    for (ClassCode code : codes) {
      ClassAdaptation c;
      c.code = code;
      c.mass_before = rep.domain_before.Find(code)->mass;
      c.mass_after = rep.domain_after.Find(code)->mass;
      for (size_t k = 0; k < kn; ++k) {
        if (prior[k].code != code) continue;
        c.prior_before += prior[k].prior;
        c.prior_after += adapted.classes[k].prior;
        c.shift = std::max(c.shift, shift[k]);
        c.clamped |= clamped[k] != 0;
      }
      rep.classes.push_back(c);
    }
  };
  auto refuse = [&](const std::string& why) {
    rep.applied = false;
    rep.warning = why;
    rep.domain_after = rep.domain_before;
    fill_classes(model, std::vector<double>(kn, 0.0), std::vector<uint8_t>(kn, 0));
    return model;
  };
  if (n < 20 * d) {
    return refuse(
        StrCat("adaptation needs at least ", 20 * d, " valid samples, the image gave ", n));
  }

  // The prior entries' factors, and which entries keep a frequency block.
  std::vector<Terms> prior_terms(kn);
  for (size_t k = 0; k < kn; ++k) {
    if (!MakeTerms(prior[k], &prior_terms[k])) {
      throw IncompatibleError(
          StrCat("class ", ClassName(prior[k].code), " covariance is not positive definite"));
    }
  }
  const int ni = model.intensity_count;
  auto fitted_dims = [&](const ClassModel& c) {
    return c.code == kRoad && !model.road_uses_frequency && ni < d && !options.adapt_road_frequency
               ? ni
               : d;
  };

  const double r = options.relevance * static_cast<double>(n);
  Model current = model;
  std::vector<double> shift(kn, 0.0);
  std::vector<uint8_t> clamped(kn, 0);
  double ll_prev = -std::numeric_limits<double>::infinity();
  Eigen::MatrixXd d2, resp;
  std::vector<Terms> terms;
  const double log_2pi = std::log(2.0 * M_PI);
  for (int it = 0; it <= options.max_iterations; ++it) {
    // E step under the current model.
    if (!AllDistances(current.classes, sample.x, &d2, &terms)) {
      return refuse("adaptation made a class covariance singular");
    }
    Eigen::MatrixXd logp(n, static_cast<Eigen::Index>(kn));
    for (size_t k = 0; k < kn; ++k) {
      logp.col(k) =
          (-0.5 * (d2.col(k).array() + terms[k].log_det + d * log_2pi) + terms[k].log_w).matrix();
    }
    // Labelled rows: entries of classes a row cannot be get no share of it.
    if (allowed.size() > 0) {
      logp =
          (allowed.array() > 0.5).select(logp, -std::numeric_limits<double>::infinity()).matrix();
    }
    const Eigen::VectorXd row_max = logp.rowwise().maxCoeff();
    resp = (logp.colwise() - row_max).array().exp();
    const Eigen::VectorXd row_sum = resp.rowwise().sum();
    resp.array().colwise() /= row_sum.array();
    const double ll = (row_max.array() + row_sum.array().log()).mean();
    if (!std::isfinite(ll)) return refuse("adaptation diverged (non-finite likelihood)");
    if (it == 0) rep.log_likelihood_before = ll;
    rep.log_likelihood_after = ll;
    if (std::abs(ll - ll_prev) < options.tolerance) {
      rep.converged = true;
      break;
    }
    if (it == options.max_iterations) break;
    ll_prev = ll;
    rep.iterations = it + 1;
    // M step: MAP estimates with the given model as the prior.
    double weight_sum = 0.0;
    for (size_t k = 0; k < kn; ++k) {
      const ClassModel& p = prior[k];
      ClassModel& c = current.classes[k];
      const int f = fitted_dims(p);
      const Eigen::VectorXd g = resp.col(k);
      const double nk = g.sum();
      const double alpha = nk / (nk + r);
      const Eigen::VectorXd mu0 = p.mean.head(f);
      const Eigen::MatrixXd s0 = p.covariance.topLeftCorner(f, f);
      Eigen::VectorXd m1 = mu0;
      Eigen::MatrixXd m2 = s0 + mu0 * mu0.transpose();
      if (nk > 1e-9) {
        const Eigen::MatrixXd xf = sample.x.leftCols(f);
        const Eigen::VectorXd ex = xf.transpose() * g / nk;
        const Eigen::MatrixXd exx =
            xf.transpose() * (xf.array().colwise() * g.array()).matrix() / nk;
        m1 = alpha * ex + (1.0 - alpha) * mu0;
        m2 = alpha * exx + (1.0 - alpha) * m2;
      }
      // Bounded mean shift, in the prior's Mahalanobis units.
      const Eigen::LLT<Eigen::MatrixXd> llt0(s0);
      const Eigen::MatrixXd l0 = llt0.matrixL();
      Eigen::VectorXd mu = m1;
      const double len = MahalanobisLength(l0, m1 - mu0);
      bool bounded = false;
      if (len > options.max_shift) {
        mu = mu0 + (m1 - mu0) * (options.max_shift / len);
        bounded = true;
      }
      // Scatter about the (possibly bounded) mean.
      Eigen::MatrixXd s = m2 - mu * m1.transpose() - m1 * mu.transpose() + mu * mu.transpose();
      if (!options.adapt_covariances) s = s0;
      s = 0.5 * (s + s.transpose());
      // Bounded covariance change along the prior's whitened axes.
      const Eigen::MatrixXd l0inv =
          l0.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(f, f));
      const Eigen::MatrixXd white = l0inv * s * l0inv.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (white + white.transpose()));
      Eigen::VectorXd ev = eig.eigenvalues();
      const double hi = options.max_variance_ratio, lo = 1.0 / options.max_variance_ratio;
      for (Eigen::Index i = 0; i < ev.size(); ++i) {
        if (!(ev[i] >= lo && ev[i] <= hi)) bounded = true;
        ev[i] = std::isfinite(ev[i]) ? std::clamp(ev[i], lo, hi) : 1.0;
      }
      const Eigen::MatrixXd v = l0 * eig.eigenvectors();
      c.mean.head(f) = mu;
      c.covariance.topLeftCorner(f, f) = v * ev.asDiagonal() * v.transpose();
      if (f == d && p.code == kRoad && !model.road_uses_frequency && ni < d) {
        c.covariance.topRightCorner(ni, d - ni).setZero();  // stays block diagonal
        c.covariance.bottomLeftCorner(d - ni, ni).setZero();
      }
      c.covariance = 0.5 * (c.covariance + c.covariance.transpose());
      c.prior = options.adapt_priors ? alpha * nk / static_cast<double>(n) + (1.0 - alpha) * p.prior
                                     : p.prior;
      c.sample_count = static_cast<int64_t>(std::llround(nk));
      weight_sum += c.prior;
      shift[k] = MahalanobisLength(l0, mu - mu0);
      clamped[k] = bounded ? 1 : 0;
    }
    for (auto& c : current.classes) c.prior /= weight_sum;
    BoundClassPriors(prior, options.max_prior_ratio, &current.classes);
  }

  for (const auto& c : current.classes) {
    if (!c.mean.allFinite() || !c.covariance.allFinite() || !(c.prior > 0.0)) {
      return refuse("adaptation produced non-finite values");
    }
  }
  rep.domain_after = DiagnoseDomain(current, sample);
  fill_classes(current, shift, clamped);
  if (!rep.converged) {
    return refuse(
        StrCat("adaptation did not converge in ", options.max_iterations, " EM iterations"));
  }
  for (const auto& c : rep.classes) {
    if (c.mass_before >= options.min_class_mass && c.mass_after < 0.5 * options.min_class_mass) {
      char buf[160];
      std::snprintf(buf,
                    sizeof(buf),
                    "adaptation collapsed class %s (%.1f%% of the sample before, %.2f%% after)",
                    ClassName(c.code),
                    100.0 * c.mass_before,
                    100.0 * c.mass_after);
      return refuse(buf);
    }
  }
  for (size_t a = 0; a < kn; ++a) {
    for (size_t b = a + 1; b < kn; ++b) {
      if (prior[a].code == prior[b].code) continue;
      const double before = Separation(prior[a], prior[b]);
      const double after = Separation(current.classes[a], current.classes[b]);
      if (after < options.min_separation && before >= 2.0 * options.min_separation) {
        char buf[200];
        std::snprintf(buf,
                      sizeof(buf),
                      "adaptation merged classes %s and %s (separation %.2f, %.2f before)",
                      ClassName(prior[a].code),
                      ClassName(prior[b].code),
                      after,
                      before);
        return refuse(buf);
      }
    }
  }
  rep.applied = true;
  current.training_sources.push_back("adapted (MAP EM) to the classified imagery");
  return current;
}

Model AdaptToImage(const Model& model,
                   const raster::Image& image,
                   double gsd_m,
                   const AdaptOptions& options,
                   AdaptReport* report,
                   const cv::Mat& allowed) {
  options.Check();
  AdaptSample sample;
  SampleFeatures(model, image, gsd_m, options.max_samples, &sample, allowed);
  return Adapt(model, sample, options, report);
}

}  // namespace survey::classify

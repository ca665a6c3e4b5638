// Unsupervised adaptation of the maximum-likelihood model (model.h) to the
// imagery being classified: MAP adaptation of every class entry (mean,
// covariance, prior) by EM with the model as the prior, as GMM-UBM speaker
// systems adapt a universal background model (Reynolds, Quatieri and Dunn
// 2000). All entries of all classes form one Gaussian mixture; per EM
// iteration, with responsibilities g_ik of entry k for sample x_i,
//   n_k = sum_i g_ik,  alpha_k = n_k / (n_k + r),  r = relevance x N,
//   mu_k    = alpha_k E_k[x]     + (1 - alpha_k) mu0_k,
//   Sigma_k = alpha_k E_k[x x^T] + (1 - alpha_k)(Sigma0_k + mu0_k mu0_k^T) - mu_k mu_k^T,
//   w_k     proportional to alpha_k n_k / N + (1 - alpha_k) w0_k,
// where mu0, Sigma0, w0 are the given model's and N the sample size: the
// prior counts as r samples per entry, so a class with little mass in the
// image stays near the model, one with much moves to the image's data.
//
// Safeguards, per iteration: each entry's mean moves at most max_shift
// Mahalanobis units of its prior covariance (the step is scaled back onto
// that ellipsoid), and its covariance stays within a factor max_variance_ratio
// of the prior's along every whitened axis; a road entry of a block-diagonal
// model (model.h: road on intensity only) adapts its intensity block and
// keeps its frequency block. After EM the result is refused, and the
// unadapted model kept with a warning, when EM did not converge in
// max_iterations, a value is not finite, a class the given model found in
// the sample (mass >= min_class_mass) ends under half of min_class_mass
// (collapse), or two entries of different classes end within
// min_separation Mahalanobis units of each other having been at least twice
// as far apart (one swallowed the other).
//
// The sample is a regular grid of valid pixels (deterministic: the same
// image gives the same sample and model), its features computed as the
// classifier computes them (only the sampled rows beyond the whole-image
// Gabor work).
//
// Partly labelled samples (structure as a teacher, features/teach.h; weak
// labels from road centrelines, weak_labels.h): each sample may carry the
// set of classes it can belong to (AdaptSample::allowed), and the E step
// gives it to those classes' entries only, so EM is semi-supervised: a
// sample known to be road moves only the road entries, one known not to be
// road only the others. The safeguards are the same.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "survey/classify/model.h"
#include "survey/raster/raster.h"
#include "survey/util/json_writer.h"

namespace survey::classify {

struct AdaptOptions {
  // Prior weight of each entry as a fraction of the sample size. (0, 1]
  double relevance = 0.01;
  int max_iterations = 50;  // [1, 200]
  // EM stops when the mean log-likelihood per sample changes less. (0, 1)
  double tolerance = 1e-3;
  // Largest mean shift, Mahalanobis units of the prior covariance. (0, 100]
  double max_shift = 4.0;
  // Largest covariance change along a whitened axis, either way. [1, 100]
  double max_variance_ratio = 4.0;
  // A class's total prior stays within this factor of the model's. [1, 1000]
  double max_prior_ratio = 2.0;
  bool adapt_covariances = true;
  bool adapt_priors = true;
  // Adapt a block-diagonal road entry's frequency block too (kept block
  // diagonal: no cross terms).
  bool adapt_road_frequency = false;
  double min_class_mass = 0.005;  // fraction of the sample, [0, 0.5)
  double min_separation = 1.0;    // Mahalanobis units, [0, 10]
  // Samples taken from one image (AdaptToImage); a survey takes
  // samples_per_tile from each sampled tile. [1000, 10^7]
  int64_t max_samples = 8192;

  void Check() const;  // throws OptionError naming the option
};

// A set of class codes (classes.h, 1-4) as the bits 1 << code.
constexpr uint8_t ClassBit(ClassCode code) { return static_cast<uint8_t>(1u << code); }
constexpr uint8_t kAnyClass =
    (1u << kRoad) | (1u << kGreenery) | (1u << kWater) | (1u << kBackground);
constexpr uint8_t kNotRoad = kAnyClass & ~(1u << kRoad);

// Feature vectors sampled from imagery, one row per pixel (the model's
// feature order).
struct AdaptSample {
  Eigen::MatrixXd x;  // n x dims
  // Empty (every sample may be of any class), or one ClassBit set per row:
  // the classes that row may belong to.
  std::vector<uint8_t> allowed;
  int rows() const { return static_cast<int>(x.rows()); }
};

// Appends up to `max_samples` feature vectors of `image`'s valid pixels, on
// a regular grid, to `sample` (which must be empty or of the model's
// dimension). With `allowed` (CV_8UC1 ClassBit sets at the image size), only
// pixels with a non-empty set are sampled, the grid spaced for their count,
// and each sample keeps its pixel's set. Throws as FeatureExtractor::Compute.
void SampleFeatures(const Model& model,
                    const raster::Image& image,
                    double gsd_m,
                    int64_t max_samples,
                    AdaptSample* sample,
                    const cv::Mat& allowed = cv::Mat());

// Per class: how well the model explains the pixels it labels. Mass is the
// fraction of the sample whose most likely entry is of the class (rejected
// pixels included); median_d2 the median squared Mahalanobis distance of
// those pixels to their entry, and domain_ratio that median over the
// chi-square median for the model's dimension: about 1 in the model's
// domain, several times more on imagery the model has not seen.
struct ClassDomain {
  ClassCode code = kRoad;
  double mass = 0.0;
  double median_d2 = 0.0;
  double domain_ratio = 0.0;
};
struct DomainReport {
  int64_t samples = 0;
  double rejected = 0.0;  // fraction above the model's rejection threshold
  std::vector<ClassDomain> classes;
  const ClassDomain* Find(ClassCode code) const;
  // The largest domain_ratio of a class with mass >= 1%; 0 if none.
  double WorstRatio() const;
  void WriteJson(JsonWriter* json) const;
  std::string Summary() const;  // one line: "road 12.3% (x1.4), ..."
};
DomainReport DiagnoseDomain(const Model& model, const AdaptSample& sample);

struct ClassAdaptation {
  ClassCode code = kRoad;
  double mass_before = 0.0, mass_after = 0.0;    // DomainReport masses
  double prior_before = 0.0, prior_after = 0.0;  // sum over the entries
  double shift = 0.0;                            // largest entry mean shift, Mahalanobis
  bool clamped = false;                          // a shift or covariance bound applied
};
struct AdaptReport {
  bool applied = false;  // false: the given model is returned (warning says why)
  bool converged = false;
  int iterations = 0;
  int64_t samples = 0;
  double log_likelihood_before = 0.0, log_likelihood_after = 0.0;  // per sample
  std::vector<ClassAdaptation> classes;
  DomainReport domain_before, domain_after;
  std::string warning;  // one line, empty when applied

  void WriteJson(JsonWriter* json) const;
  std::string Summary() const;  // one line
};

// The model adapted to `sample` (see above), or `model` itself with
// report->warning set when a safeguard refuses the result. Deterministic.
// A sample row whose allowed set holds no class of the model is ignored.
Model Adapt(const Model& model,
            const AdaptSample& sample,
            const AdaptOptions& options,
            AdaptReport* report = nullptr);

// SampleFeatures(options.max_samples, allowed) of the image, then Adapt.
Model AdaptToImage(const Model& model,
                   const raster::Image& image,
                   double gsd_m,
                   const AdaptOptions& options,
                   AdaptReport* report = nullptr,
                   const cv::Mat& allowed = cv::Mat());

}  // namespace survey::classify

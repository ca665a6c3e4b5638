// The maximum-likelihood classifier's model (seed section 3.1): one
// multivariate Gaussian per class over the feature vector x,
//   p(x | c) = N(x; mu_c, Sigma_c),
//   c*(x) = argmax_c [log P(c) + log p(x | c)]
//         = argmin_c [d_c^2(x) + log det Sigma_c - 2 log P(c)],
//   d_c^2(x) = (x - mu_c)^T Sigma_c^-1 (x - mu_c),
// with a rejection threshold: a pixel whose winning class has d^2 above the
// chi-square quantile chi2_D(rejection_probability) is left unclassified (255).
//
// As in the paper, road is modelled on intensity features only: its Gaussian
// is block-diagonal, the intensity block trained on road samples and the
// frequency block the pooled distribution of all training samples, so
// frequency features do not discriminate road from the rest while greenery,
// water and background use them fully. (`road_uses_frequency` = true trains
// road like the others.)
//
// A class may also be a mixture of K Gaussians (`TrainOptions::components`):
// then `classes` holds K entries of the same code, each with its own mean,
// covariance and prior P(c) w_k, and the rule above runs over the entries
// (the most likely component decides: ML over sub-classes).
//
// The model file is YAML (OpenCV FileStorage), human-readable and versioned:
// `format: survey-ml-classifier`, `format_version: 1` (one Gaussian per class)
// or 2 (a class may have several entries). An optional `radiometry` block
// (radiometry.h: per training image, per band quantiles) needs no version of
// its own: readers that predate it ignore it, and a model without it loads
// with `radiometry` empty (no normalisation possible).
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "survey/classify/classes.h"
#include "survey/classify/features.h"
#include "survey/classify/radiometry.h"
#include "survey/raster/raster.h"

namespace survey::classify {

struct ClassModel {
  ClassCode code = kRoad;
  int64_t sample_count = 0;
  double prior = 0.0;
  Eigen::VectorXd mean;
  Eigen::MatrixXd covariance;  // regularised, symmetric positive definite
};

struct Model {
  static constexpr int kFormatVersion = 2;  // the newest this version reads

  raster::BandLayout layout = raster::BandLayout::kRgb;
  FeatureOptions features;
  std::vector<std::string> feature_names;
  int intensity_count = 0;
  bool road_uses_frequency = false;
  double rejection_probability = 0.999;  // chi-square quantile; 1 disables rejection
  std::vector<ClassModel> classes;       // the trained classes, code order
  std::vector<std::string> training_sources;
  // The training images' radiometry (radiometry.h); empty in older models.
  TrainingRadiometry radiometry;
  std::string software_version;
  std::string created_utc;

  int dims() const { return static_cast<int>(feature_names.size()); }
  // The first entry of a class (its only one without mixtures).
  const ClassModel* Find(ClassCode code) const;
  // Entries of a class: 1, or K for a mixture.
  int ComponentCount(ClassCode code) const;

  // Throws IncompatibleError if an image's band layout is not the model's;
  // the one-line message names `what` and both layouts.
  void CheckCompatible(raster::BandLayout image_layout, const std::string& what) const;
  // The same, but passes when a band mapping (raster::CanMapLayout) makes
  // the image fit (FitImage), for a reader that applies it to every tile.
  void CheckCanFit(raster::BandLayout image_layout, const std::string& what) const;
  // Makes `image` fit the model: nothing when it has the model's layout,
  // else the documented band mapping (raster::MapToLayout: rgbn -> rgb drops
  // NIR, rgb/rgbn -> gray takes the luma). Returns a one-line note saying
  // which mapping was applied ("" when none); throws as CheckCompatible.
  std::string FitImage(raster::Image* image, const std::string& what) const;

  // Writes the YAML model atomically (util/atomic_file.h): a failure, a
  // full disk included, leaves an existing file as it was. Throws
  // OutputError.
  void Save(const std::string& path) const;
  // Throws InputError (missing, larger than 64 MB, nested deeper than 64
  // levels, unparsable) or IncompatibleError (a newer format version, an
  // inconsistent model); every message starts with `path`.
  static Model Load(const std::string& path);
  // The same for YAML text; `what` names it in the messages.
  static Model Parse(const std::string& yaml, const std::string& what);
};

// Chi-square quantile for `dof` degrees of freedom, p in (0, 1) (bisection on
// the regularised incomplete gamma function, to about 1e-10 relative).
double ChiSquareQuantile(int dof, double probability);

}  // namespace survey::classify

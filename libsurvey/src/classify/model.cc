#include "survey/classify/model.h"

#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "survey/util/error.h"

namespace survey::classify {
namespace {

constexpr const char* kFormatName = "survey-ml-classifier";

// Regularised lower incomplete gamma function P(a, x) (series below a + 1,
// Lentz continued fraction above; Numerical Recipes 6.2).
double GammaP(double a, double x) {
  if (x <= 0.0) return 0.0;
  const double log_prefix = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000 && std::abs(term) > 1e-15 * std::abs(sum); ++n) {
      term *= x / (a + n);
      sum += term;
    }
    return sum * std::exp(log_prefix);
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-15) break;
  }
  return 1.0 - std::exp(log_prefix) * h;
}

}  // namespace

double ChiSquareQuantile(int dof, double probability) {
  SURVEY_CHECK(dof >= 1 && probability > 0.0 && probability < 1.0);
  // Bisection on the CDF P(dof / 2, x / 2).
  double lo = 0.0, hi = dof + 10.0 * std::sqrt(2.0 * dof) + 100.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (GammaP(0.5 * dof, 0.5 * mid) < probability ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

const ClassModel* Model::Find(ClassCode code) const {
  for (const auto& c : classes) {
    if (c.code == code) return &c;
  }
  return nullptr;
}

int Model::ComponentCount(ClassCode code) const {
  return static_cast<int>(
      std::count_if(classes.begin(), classes.end(), [&](const ClassModel& c) { return c.code == code; }));
}

void Model::CheckCompatible(raster::BandLayout image_layout, const std::string& what) const {
  if (image_layout != layout) {
    throw IncompatibleError(StrCat(what,
                                   " has band layout '",
                                   raster::BandLayoutName(image_layout),
                                   "' (",
                                   raster::ColourBandCount(image_layout),
                                   " colour bands) but the model was trained on '",
                                   raster::BandLayoutName(layout),
                                   "' (",
                                   raster::ColourBandCount(layout),
                                   " colour bands): train a model for this imagery"));
  }
}

void Model::Save(const std::string& path) const {
  const std::string tmp = path + ".partial.yml";
  try {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw OutputError(StrCat(path, ": cannot open for writing"));
    fs << "format" << kFormatName;
    // Version 1 readers take a model without mixtures.
    bool mixture = false;
    for (const auto& c : classes) mixture |= ComponentCount(c.code) > 1;
    fs << "format_version" << (mixture ? 2 : 1);
    fs << "software_version" << software_version;
    fs << "created_utc" << created_utc;
    fs << "band_layout" << raster::BandLayoutName(layout);
    fs << "feature_options"
       << "{";
    fs << "variance_window_m" << features.variance_window_m;
    fs << "gabor_wavelengths_m" << features.gabor_wavelengths_m;
    fs << "gabor_orientations" << features.gabor_orientations;
    fs << "}";
    fs << "features" << feature_names;
    fs << "intensity_feature_count" << intensity_count;
    fs << "road_uses_frequency" << static_cast<int>(road_uses_frequency);
    fs << "rejection_probability" << rejection_probability;
    fs << "training_sources" << training_sources;
    fs << "classes"
       << "[";
    for (const auto& c : classes) {
      cv::Mat mean, cov;
      cv::eigen2cv(c.mean, mean);
      cv::eigen2cv(c.covariance, cov);
      fs << "{";
      fs << "name" << ClassName(c.code);
      fs << "code" << static_cast<int>(c.code);
      fs << "samples" << static_cast<double>(c.sample_count);
      fs << "prior" << c.prior;
      fs << "mean" << mean;
      fs << "covariance" << cov;
      fs << "}";
    }
    fs << "]";
    fs.release();
  } catch (const cv::Exception& e) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw OutputError(StrCat(path, ": cannot write model: ", e.what()));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw OutputError(StrCat(path, ": cannot write model: ", ec.message()));
  }
}

Model Model::Load(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(StrCat(path, ": no such model file"));
  Model m;
  int version = 0;
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw InputError(StrCat(path, ": not a model file (not YAML)"));
    std::string format;
    fs["format"] >> format;
    if (format != kFormatName) {
      throw InputError(StrCat(path, ": not a survey classifier model (format '", format, "')"));
    }
    fs["format_version"] >> version;
    if (version > kFormatVersion) {
      throw IncompatibleError(StrCat(path,
                                     ": model format version ",
                                     version,
                                     " is newer than this survey supports (",
                                     kFormatVersion,
                                     "): upgrade survey"));
    }
    fs["software_version"] >> m.software_version;
    fs["created_utc"] >> m.created_utc;
    std::string layout;
    fs["band_layout"] >> layout;
    m.layout = raster::BandLayoutFromName(layout);
    cv::FileNode fo = fs["feature_options"];
    fo["variance_window_m"] >> m.features.variance_window_m;
    fo["gabor_wavelengths_m"] >> m.features.gabor_wavelengths_m;
    fo["gabor_orientations"] >> m.features.gabor_orientations;
    fs["features"] >> m.feature_names;
    fs["intensity_feature_count"] >> m.intensity_count;
    int road_freq = 0;
    fs["road_uses_frequency"] >> road_freq;
    m.road_uses_frequency = road_freq != 0;
    fs["rejection_probability"] >> m.rejection_probability;
    fs["training_sources"] >> m.training_sources;
    for (const auto& node : fs["classes"]) {
      ClassModel c;
      int code = 0;
      node["code"] >> code;
      c.code = ClassFromName(std::to_string(code));
      double samples = 0;
      node["samples"] >> samples;
      c.sample_count = static_cast<int64_t>(samples);
      node["prior"] >> c.prior;
      cv::Mat mean, cov;
      node["mean"] >> mean;
      node["covariance"] >> cov;
      if (mean.empty() || cov.empty()) throw InputError("class without mean or covariance");
      cv::cv2eigen(mean, c.mean);
      cv::cv2eigen(cov, c.covariance);
      m.classes.push_back(c);
    }
  } catch (const cv::Exception& e) {
    // OpenCV's own message spans lines and names its sources: keep its gist.
    std::string msg = e.msg;
    for (char& ch : msg) {
      if (ch == '\n' || ch == '\r') ch = ' ';
    }
    throw InputError(StrCat(path, ": not a valid model file (", msg, ")"));
  } catch (const InputError& e) {
    if (std::string(e.what()).rfind(path, 0) == 0) throw;
    throw InputError(StrCat(path, ": ", e.what()));
  }
  try {
    m.features.Check();
  } catch (const OptionError& e) {
    throw IncompatibleError(StrCat(path, ": invalid feature options in the model: ", e.what()));
  }
  // Consistency: the feature list must be what this version computes.
  int ic = 0;
  if (FeatureNames(m.features, m.layout, &ic) != m.feature_names || ic != m.intensity_count) {
    throw IncompatibleError(StrCat(path,
                                   ": the model's feature list does not match what this "
                                   "survey computes for its options"));
  }
  if (m.classes.size() < 2) {
    throw IncompatibleError(StrCat(path, ": a model needs at least two classes"));
  }
  std::vector<int> seen;
  for (const auto& c : m.classes) {
    if (c.mean.size() != m.dims() || c.covariance.rows() != m.dims() ||
        c.covariance.cols() != m.dims()) {
      throw IncompatibleError(
          StrCat(path, ": class ", ClassName(c.code), " has the wrong dimension"));
    }
    if (!c.mean.allFinite() || !c.covariance.allFinite()) {
      throw IncompatibleError(
          StrCat(path, ": class ", ClassName(c.code), " has non-finite mean or covariance values"));
    }
    if (!(c.prior > 0.0 && c.prior <= 1.0)) {
      throw IncompatibleError(
          StrCat(path, ": class ", ClassName(c.code), " has prior ", c.prior, ", outside (0, 1]"));
    }
    if (version < 2 && std::find(seen.begin(), seen.end(), c.code) != seen.end()) {
      throw IncompatibleError(StrCat(path, ": class ", ClassName(c.code), " appears twice"));
    }
    seen.push_back(c.code);
  }
  if (!(m.rejection_probability > 0.0 && m.rejection_probability <= 1.0)) {
    throw IncompatibleError(StrCat(path, ": rejection_probability must be in (0, 1]"));
  }
  return m;
}

}  // namespace survey::classify

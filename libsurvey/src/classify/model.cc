#include "survey/classify/model.h"

#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "survey/util/atomic_file.h"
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

// A model is tens of kilobytes; the YAML reader recurses once per nesting
// level, so deep nesting (a 100 KB file of '[') overflows its stack.
constexpr int64_t kMaxModelBytes = 64 << 20;
constexpr int kMaxModelNesting = 64;  // flow brackets, or "- " on one line
constexpr int kMaxModelIndentColumns = 256;

// The deepest nesting in YAML text, found without parsing: flow brackets
// outside quotes and comments, and per line its indentation (in columns,
// a level needs at least one) and its compact block-sequence dashes. Returns
// the 1-based line where a limit is passed, 0 if none is.
int FirstTooDeepLine(const std::string& text) {
  int line = 1, flow = 0;
  size_t i = 0;
  while (i < text.size()) {
    // Start of a line: indentation, then "- " indicators.
    int indent = 0, dashes = 0;
    while (i < text.size() && text[i] == ' ') ++indent, ++i;
    while (i + 1 < text.size() && text[i] == '-' && (text[i + 1] == ' ' || text[i + 1] == '\t')) {
      ++dashes;
      i += 2;
      while (i < text.size() && text[i] == ' ') ++i;
    }
    if (indent > kMaxModelIndentColumns || dashes > kMaxModelNesting) return line;
    char quote = 0;
    for (; i < text.size() && text[i] != '\n'; ++i) {
      const char c = text[i];
      if (quote) {
        if (c == quote) quote = 0;
        continue;
      }
      if (c == '\'' || c == '"') {
        quote = c;
      } else if (c == '#') {
        while (i < text.size() && text[i] != '\n') ++i;
        break;
      } else if (c == '[' || c == '{') {
        if (++flow > kMaxModelNesting) return line;
      } else if (c == ']' || c == '}') {
        flow = std::max(0, flow - 1);
      }
    }
    ++i;  // the newline
    ++line;
  }
  return 0;
}

// The model file's text, refused when it is too large.
std::string ReadModelText(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(StrCat(path, ": no such model file"));
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(StrCat(path, ": is a folder, not a model file"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(StrCat(path, ": cannot read the model file"));
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
    text.append(buffer, static_cast<size_t>(in.gcount()));
    if (static_cast<int64_t>(text.size()) > kMaxModelBytes) {
      throw InputError(
          StrCat(path, ": not a model file (larger than ", kMaxModelBytes >> 20, " MB)"));
    }
  }
  if (in.bad()) throw InputError(StrCat(path, ": cannot read the model file"));
  return text;
}

// The optional radiometry block (radiometry.h). Recorded at other quantile
// levels (a later version's) it is left out, not refused: the model still
// classifies. Inconsistent values are refused (InputError).
void ParseRadiometry(const cv::FileNode& node, raster::BandLayout layout, TrainingRadiometry* out) {
  if (node.empty() || node.isNone()) return;
  std::vector<double> levels;
  node["levels"] >> levels;
  if (levels != std::vector<double>(kRadiometryLevels.begin(), kRadiometryLevels.end())) return;
  std::vector<std::string> bands;
  node["bands"] >> bands;
  if (bands != RadiometryBandNames(layout)) {
    throw InputError("radiometry: its bands are not the band layout's");
  }
  const cv::FileNode images = node["images"];
  if (images.size() > 4096) throw InputError("radiometry: more than 4096 images");
  for (const auto& in : images) {
    ImageRadiometry r;
    in["source"] >> r.source;
    double samples = 0;
    in["samples"] >> samples;
    if (!(samples >= 1.0 && samples <= 9e15)) {
      throw InputError(StrCat("radiometry: samples ", samples, " is not a count"));
    }
    r.samples = static_cast<int64_t>(samples);
    for (const auto& qn : in["quantiles"]) {
      std::vector<double> q;
      qn >> q;
      if (q.size() != levels.size()) throw InputError("radiometry: a band of the wrong size");
      for (size_t k = 0; k < q.size(); ++k) {
        if (!(q[k] >= -1.0 && q[k] <= 256.0) || (k > 0 && q[k] < q[k - 1])) {
          throw InputError("radiometry: quantiles outside [-1, 256] or decreasing");
        }
      }
      r.quantiles.push_back(std::move(q));
    }
    if (r.quantiles.size() != bands.size()) {
      throw InputError("radiometry: an image with the wrong band count");
    }
    out->images.push_back(std::move(r));
  }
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
  return static_cast<int>(std::count_if(
      classes.begin(), classes.end(), [&](const ClassModel& c) { return c.code == code; }));
}

namespace {

std::string LayoutMismatch(raster::BandLayout image_layout,
                           raster::BandLayout model_layout,
                           const std::string& what) {
  return StrCat(what,
                " has band layout '",
                raster::BandLayoutName(image_layout),
                "' (",
                raster::ColourBandCount(image_layout),
                " colour bands) but the model was trained on '",
                raster::BandLayoutName(model_layout),
                "' (",
                raster::ColourBandCount(model_layout),
                raster::CanMapLayout(image_layout, model_layout)
                    ? " colour bands): map its bands first (Model::FitImage)"
                    : " colour bands) and no band mapping applies (only rgbn -> rgb and "
                      "rgb/rgbn -> gray): train a model for this imagery");
}

}  // namespace

void Model::CheckCompatible(raster::BandLayout image_layout, const std::string& what) const {
  if (image_layout != layout) throw IncompatibleError(LayoutMismatch(image_layout, layout, what));
}

void Model::CheckCanFit(raster::BandLayout image_layout, const std::string& what) const {
  if (!raster::CanMapLayout(image_layout, layout)) {
    throw IncompatibleError(LayoutMismatch(image_layout, layout, what));
  }
}

std::string Model::FitImage(raster::Image* image, const std::string& what) const {
  const raster::BandLayout from = image->layout;
  if (from == layout) return "";
  CheckCanFit(from, what);
  raster::MapToLayout(image, layout);
  return StrCat(what,
                " is '",
                raster::BandLayoutName(from),
                "' and the model '",
                raster::BandLayoutName(layout),
                "': ",
                layout == raster::BandLayout::kGray ? "classified on its luma (Rec. 601)"
                                                    : "classified on bands 1-3 (R, G, B)");
}

void Model::Save(const std::string& path) const {
  // Serialised in memory, then written with every write checked: a
  // FileStorage on a file does not report a full disk.
  std::string yaml;
  try {
    cv::FileStorage fs(
        ".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw OutputError(StrCat(path, ": cannot serialise the model"));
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
    if (!radiometry.empty()) {
      fs << "radiometry"
         << "{";
      fs << "levels" << std::vector<double>(kRadiometryLevels.begin(), kRadiometryLevels.end());
      fs << "bands" << RadiometryBandNames(layout);
      fs << "images"
         << "[";
      for (const ImageRadiometry& r : radiometry.images) {
        fs << "{";
        fs << "source" << r.source;
        fs << "samples" << static_cast<double>(r.samples);
        fs << "quantiles"
           << "[";
        for (const auto& q : r.quantiles) fs << q;
        fs << "]";
        fs << "}";
      }
      fs << "]";
      fs << "}";
    }
    yaml = fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    throw OutputError(StrCat(path, ": cannot write model: ", e.what()));
  }
  WriteTextAtomically(path, yaml);
}

Model Model::Load(const std::string& path) { return Parse(ReadModelText(path), path); }

Model Model::Parse(const std::string& text, const std::string& path) {
  // Before the YAML reader, which recurses once per nesting level.
  if (const int line = FirstTooDeepLine(text)) {
    throw InputError(StrCat(path,
                            ": not a model file (YAML nested deeper than ",
                            kMaxModelNesting,
                            " levels or indented beyond ",
                            kMaxModelIndentColumns,
                            " columns at line ",
                            line,
                            ")"));
  }
  Model m;
  int version = 0;
  try {
    cv::FileStorage fs(
        text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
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
      // Checked before the conversion, which is undefined beyond int64.
      if (!(samples >= 0.0 && samples <= 9e15)) {
        throw InputError(StrCat("class ", code, ": samples ", samples, " is not a count"));
      }
      c.sample_count = static_cast<int64_t>(samples);
      node["prior"] >> c.prior;
      cv::Mat mean, cov;
      // The matrix header's size before OpenCV allocates it (a model has a
      // few dozen features; found by tests/fuzz/model_yaml: 120 GB asked).
      for (const char* key : {"mean", "covariance"}) {
        const cv::FileNode matrix = node[key];
        if (matrix.isMap() &&
            (static_cast<int>(matrix["rows"]) > 1024 || static_cast<int>(matrix["cols"]) > 1024)) {
          throw InputError(StrCat("class ", code, ": ", key, " larger than 1024 x 1024"));
        }
      }
      node["mean"] >> mean;
      node["covariance"] >> cov;
      if (mean.empty() || cov.empty()) throw InputError("class without mean or covariance");
      cv::cv2eigen(mean, c.mean);
      cv::cv2eigen(cov, c.covariance);
      m.classes.push_back(c);
    }
    ParseRadiometry(fs["radiometry"], m.layout, &m.radiometry);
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
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    // OpenCV's YAML reader also fails with standard exceptions on some
    // malformed text (std::length_error for NUL bytes in keys, found by
    // tests/fuzz/model_yaml).
    throw InputError(StrCat(path, ": not a valid model file (", e.what(), ")"));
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

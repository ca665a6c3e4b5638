// Radiometric normalisation (issue 14): a brighter, more saturated or
// differently stretched sensor is brought back into the model's domain
// before its features are computed.
//
// Training records, per training image and per band (R, G, B[, NIR] or
// gray, in 8-bit units after the reader's scaling), the quantiles of its
// valid pixels at kRadiometryLevels (Model::radiometry). An image to
// classify is measured the same way; per band b, with its median m_b and
// interquartile range s_b = q75 - q25, the transform is linear,
//   y = m*_b + g_b (x - m_b),   g_b = s*_b / s_b,
// a 256-entry table applied to the valid pixels only (nodata is neither
// measured nor changed). Robust location and scale only, not the whole
// histogram: a scene whose class mix differs from training (a desert
// against lawns) moves the quantiles' shape, and matching it would repaint
// the classes; a sensor's gain and offset move location and scale.
//
// Targets (m*, s*), by NormaliseMode:
//   kEnvelope  the nearest point of the range the training images span:
//              m*_b = clamp(m_b, min_i m_ib - tol, max_i m_ib + tol), s*_b
//              likewise in log scale; an image inside the envelope is left
//              as it is (identity), so the model's own imagery does not move
//   kMatch     the training images' mean median and mean (geometric) IQR
// Safeguards: g_b within [1 / max_gain, max_gain], |m*_b - m_b| at most
// max_shift levels (clamped, and reported as clamped); a band whose IQR is
// under 2 levels (flat, nearly empty or saturated) is left as it is; a model
// without recorded radiometry (trained before this, or a hand-made file)
// gives the identity with a note. Deterministic: the same image and model
// give the same table.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "survey/raster/raster.h"
#include "survey/util/json_writer.h"

namespace survey::classify {

struct Model;

// Quantile levels recorded per band (fractions of the valid pixels).
constexpr std::array<double, 7> kRadiometryLevels = {0.02, 0.10, 0.25, 0.50, 0.75, 0.90, 0.98};
constexpr int kMedianLevel = 3;
constexpr int kQ25Level = 2;
constexpr int kQ75Level = 4;

// Band names in the recorded order for a layout: "gray"; "red", "green",
// "blue"; plus "nir" for rgbn.
std::vector<std::string> RadiometryBandNames(raster::BandLayout layout);

// Per band 256-bin histograms of valid pixels, accumulated over one image or
// several tiles (a survey's sample).
class BandHistograms {
 public:
  explicit BandHistograms(raster::BandLayout layout);
  // Adds the valid pixels of `image` (of this layout; IncompatibleError
  // otherwise). With `step` > 1 only every step-th row and column.
  void Add(const raster::Image& image, int step = 1);
  int64_t count() const { return count_; }
  raster::BandLayout layout() const { return layout_; }
  // The value at quantile level p in [0, 1] of band b, in 8-bit units,
  // interpolated within the bin (a bin v covers [v - 0.5, v + 0.5)); 0 when
  // count() == 0.
  double Quantile(int band, double p) const;

 private:
  raster::BandLayout layout_;
  std::vector<std::array<int64_t, 256>> bins_;  // per band, recorded order
  int64_t count_ = 0;
};

// One image's quantiles: quantiles[b][k] at kRadiometryLevels[k].
struct ImageRadiometry {
  std::string source;
  int64_t samples = 0;
  std::vector<std::vector<double>> quantiles;
  double median(int b) const { return quantiles[b][kMedianLevel]; }
  double iqr(int b) const { return quantiles[b][kQ75Level] - quantiles[b][kQ25Level]; }
};
ImageRadiometry MeasureRadiometry(const BandHistograms& histograms, const std::string& source);
// Of one image, every valid pixel.
ImageRadiometry MeasureRadiometry(const raster::Image& image, const std::string& source);

// What the model records: the band layout's bands and per training image
// its quantiles. Empty for models trained before it was recorded.
struct TrainingRadiometry {
  std::vector<ImageRadiometry> images;
  bool empty() const { return images.empty(); }
};

enum class NormaliseMode { kOff, kEnvelope, kMatch };
// "off", "envelope", "match"; FromName throws OptionError naming --normalise.
const char* NormaliseModeName(NormaliseMode mode);
NormaliseMode NormaliseModeFromName(const std::string& name);

struct NormaliseOptions {
  NormaliseMode mode = NormaliseMode::kOff;
  double max_gain = 2.0;    // per band gain within [1/max_gain, max_gain]; [1, 8]
  double max_shift = 64.0;  // largest median shift, 8-bit levels; [0, 255]
  // kEnvelope: the training range widened by this fraction of the
  // training images' mean IQR (median) and by this factor's log (IQR). [0, 1]
  double tolerance = 0.1;
  bool enabled() const { return mode != NormaliseMode::kOff; }
  void Check() const;  // throws OptionError naming the option
};

struct BandTransform {
  std::string band;
  double median = 0.0, iqr = 0.0;                // measured on the image
  double target_median = 0.0, target_iqr = 0.0;  // after the safeguards
  double gain = 1.0, offset = 0.0;               // y = gain x + offset
  bool clamped = false;                          // a gain or shift bound applied
};

// The per-band table an image gets (identity when nothing applies).
struct RadiometricTransform {
  NormaliseMode mode = NormaliseMode::kOff;
  bool applied = false;  // some band changes
  int64_t samples = 0;   // pixels measured
  std::vector<BandTransform> bands;
  std::string note;  // why nothing applies ("" when applied)
  // The model records no training radiometry: callers warn (nothing can
  // be normalised with it).
  bool missing_radiometry = false;

  // Maps the valid pixels of `image` (of the measured layout) through the
  // tables in place; nothing when !applied.
  void Apply(raster::Image* image) const;
  void WriteJson(JsonWriter* json) const;
  std::string Summary() const;  // one line
};

// The transform bringing an image of radiometry `image` into `training`'s
// domain (see above). `layout` names the bands.
RadiometricTransform NormalisationFor(const TrainingRadiometry& training,
                                      raster::BandLayout layout,
                                      const ImageRadiometry& image,
                                      const NormaliseOptions& options);

// Measures `image` (already of the model's layout: Model::FitImage), then
// applies NormalisationFor(model.radiometry, ...) to it in place; returns
// what was applied. `what` names the image in the measurement.
RadiometricTransform NormaliseToModel(const Model& model,
                                      raster::Image* image,
                                      const NormaliseOptions& options,
                                      const std::string& what = "the image");

}  // namespace survey::classify

#include "survey/classify/radiometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "survey/classify/model.h"
#include "survey/util/error.h"

namespace survey::classify {
namespace {

// Bands whose IQR is under this (8-bit levels) are flat: left as they are.
constexpr double kMinIqr = 2.0;

}  // namespace

std::vector<std::string> RadiometryBandNames(raster::BandLayout layout) {
  switch (layout) {
    case raster::BandLayout::kGray:
      return {"gray"};
    case raster::BandLayout::kRgb:
      return {"red", "green", "blue"};
    case raster::BandLayout::kRgbNir:
      return {"red", "green", "blue", "nir"};
  }
  return {};
}

BandHistograms::BandHistograms(raster::BandLayout layout)
    : layout_(layout), bins_(RadiometryBandNames(layout).size()) {
  for (auto& b : bins_) b.fill(0);
}

void BandHistograms::Add(const raster::Image& image, int step) {
  if (image.layout != layout_) {
    throw IncompatibleError(StrCat("radiometry of a '",
                                   raster::BandLayoutName(image.layout),
                                   "' image accumulated with '",
                                   raster::BandLayoutName(layout_),
                                   "' ones"));
  }
  SURVEY_CHECK(step >= 1);
  const int channels = image.colour.channels();
  const bool nir = layout_ == raster::BandLayout::kRgbNir;
  const bool has_mask = !image.valid.empty();
  for (int r = 0; r < image.height(); r += step) {
    const uint8_t* c = image.colour.ptr<uint8_t>(r);
    const uint8_t* n = nir ? image.nir.ptr<uint8_t>(r) : nullptr;
    const uint8_t* v = has_mask ? image.valid.ptr<uint8_t>(r) : nullptr;
    for (int x = 0; x < image.width(); x += step) {
      if (v && !v[x]) continue;
      const uint8_t* p = c + x * channels;
      if (channels == 1) {
        ++bins_[0][p[0]];
      } else {
        ++bins_[0][p[2]];
        ++bins_[1][p[1]];
        ++bins_[2][p[0]];
      }
      if (n) ++bins_[3][n[x]];
      ++count_;
    }
  }
}

double BandHistograms::Quantile(int band, double p) const {
  SURVEY_CHECK(band >= 0 && band < static_cast<int>(bins_.size()) && p >= 0.0 && p <= 1.0);
  if (count_ == 0) return 0.0;
  const double target = p * static_cast<double>(count_);
  double below = 0.0;
  for (int v = 0; v < 256; ++v) {
    const double n = static_cast<double>(bins_[band][v]);
    if (n > 0.0 && below + n >= target) return v - 0.5 + (target - below) / n;
    below += n;
  }
  return 255.0;
}

ImageRadiometry MeasureRadiometry(const BandHistograms& histograms, const std::string& source) {
  ImageRadiometry r;
  r.source = source;
  r.samples = histograms.count();
  const size_t bands = RadiometryBandNames(histograms.layout()).size();
  r.quantiles.resize(bands);
  for (size_t b = 0; b < bands; ++b) {
    for (double p : kRadiometryLevels) {
      r.quantiles[b].push_back(histograms.Quantile(static_cast<int>(b), p));
    }
  }
  return r;
}

ImageRadiometry MeasureRadiometry(const raster::Image& image, const std::string& source) {
  BandHistograms h(image.layout);
  h.Add(image);
  return MeasureRadiometry(h, source);
}

const char* NormaliseModeName(NormaliseMode mode) {
  switch (mode) {
    case NormaliseMode::kOff:
      return "off";
    case NormaliseMode::kEnvelope:
      return "envelope";
    case NormaliseMode::kMatch:
      return "match";
  }
  return "?";
}

NormaliseMode NormaliseModeFromName(const std::string& name) {
  for (NormaliseMode m : {NormaliseMode::kOff, NormaliseMode::kEnvelope, NormaliseMode::kMatch}) {
    if (name == NormaliseModeName(m)) return m;
  }
  throw OptionError(StrCat("--normalise must be off, envelope or match, not '", name, "'"));
}

void NormaliseOptions::Check() const {
  if (!(max_gain >= 1.0 && max_gain <= 8.0)) {
    throw OptionError(StrCat("--normalise-max-gain must be in [1, 8], not ", max_gain));
  }
  if (!(max_shift >= 0.0 && max_shift <= 255.0)) {
    throw OptionError(StrCat("--normalise-max-shift must be in [0, 255], not ", max_shift));
  }
  if (!(tolerance >= 0.0 && tolerance <= 1.0)) {
    throw OptionError(StrCat("normalise tolerance must be in [0, 1], not ", tolerance));
  }
}

RadiometricTransform NormalisationFor(const TrainingRadiometry& training,
                                      raster::BandLayout layout,
                                      const ImageRadiometry& image,
                                      const NormaliseOptions& options) {
  options.Check();
  RadiometricTransform t;
  t.mode = options.mode;
  t.samples = image.samples;
  const std::vector<std::string> names = RadiometryBandNames(layout);
  if (!options.enabled()) {
    t.note = "normalisation off";
    return t;
  }
  if (training.empty()) {
    t.note = "the model records no training radiometry (trained before it was recorded)";
    t.missing_radiometry = true;
    return t;
  }
  if (image.samples == 0) {
    t.note = "no valid pixel to measure";
    return t;
  }
  for (const auto& ti : training.images) {
    if (ti.quantiles.size() != names.size()) {
      t.note = "the model's training radiometry has another band count";
      return t;
    }
  }
  SURVEY_CHECK(image.quantiles.size() == names.size());
  const double log_gain = std::log(options.max_gain);
  for (size_t b = 0; b < names.size(); ++b) {
    const int band = static_cast<int>(b);
    BandTransform bt;
    bt.band = names[b];
    bt.median = image.median(band);
    bt.iqr = image.iqr(band);
    bt.target_median = bt.median;
    bt.target_iqr = bt.iqr;
    // The training images' medians and IQRs (log scale for the IQR).
    double m_lo = 1e300, m_hi = -1e300, s_lo = 1e300, s_hi = -1e300, m_sum = 0.0, s_sum = 0.0;
    for (const auto& ti : training.images) {
      const double m = ti.median(band), s = std::log(std::max(ti.iqr(band), kMinIqr));
      m_lo = std::min(m_lo, m), m_hi = std::max(m_hi, m), m_sum += m;
      s_lo = std::min(s_lo, s), s_hi = std::max(s_hi, s), s_sum += s;
    }
    const double n = static_cast<double>(training.images.size());
    if (bt.iqr >= kMinIqr) {
      const double log_s = std::log(bt.iqr);
      double target_m = 0.0, target_log_s = 0.0;
      if (options.mode == NormaliseMode::kMatch) {
        target_m = m_sum / n;
        target_log_s = s_sum / n;
      } else {
        const double tol_m = options.tolerance * std::exp(s_sum / n);
        const double tol_s = std::log1p(options.tolerance);
        target_m = std::clamp(bt.median, m_lo - tol_m, m_hi + tol_m);
        target_log_s = std::clamp(log_s, s_lo - tol_s, s_hi + tol_s);
      }
      double log_g = target_log_s - log_s;
      if (std::abs(log_g) > log_gain) {
        log_g = std::clamp(log_g, -log_gain, log_gain);
        bt.clamped = true;
      }
      double shift = target_m - bt.median;
      if (std::abs(shift) > options.max_shift) {
        shift = std::clamp(shift, -options.max_shift, options.max_shift);
        bt.clamped = true;
      }
      bt.gain = std::exp(log_g);
      bt.target_median = bt.median + shift;
      bt.target_iqr = bt.iqr * bt.gain;
      bt.offset = bt.target_median - bt.gain * bt.median;
    }
    // Under a hundredth of a level's change anywhere in [0, 255]: identity.
    const bool moves = std::abs(bt.gain - 1.0) * 255.0 > 0.01 || std::abs(bt.offset) > 0.01;
    if (!moves) bt.gain = 1.0, bt.offset = 0.0;
    t.applied |= moves;
    t.bands.push_back(bt);
  }
  if (!t.applied) t.note = "the image is inside the model's training range";
  return t;
}

void RadiometricTransform::Apply(raster::Image* image) const {
  if (!applied) return;
  SURVEY_CHECK(bands.size() == RadiometryBandNames(image->layout).size());
  std::vector<cv::Mat> luts;
  for (const BandTransform& b : bands) {
    cv::Mat lut(1, 256, CV_8UC1);
    for (int v = 0; v < 256; ++v) {
      lut.at<uint8_t>(v) = cv::saturate_cast<uint8_t>(std::lround(b.gain * v + b.offset));
    }
    luts.push_back(lut);
  }
  // Nodata pixels keep their values: the copy is masked by `valid`.
  const auto map = [&](const cv::Mat& plane, const cv::Mat& lut) {
    cv::Mat out;
    cv::LUT(plane, lut, out);
    if (!image->valid.empty()) {
      cv::Mat kept = plane.clone();
      out.copyTo(kept, image->valid);
      return kept;
    }
    return out;
  };
  if (image->layout == raster::BandLayout::kGray) {
    image->colour = map(image->colour, luts[0]);
    return;
  }
  std::vector<cv::Mat> bgr;
  cv::split(image->colour, bgr);
  bgr[2] = map(bgr[2], luts[0]);
  bgr[1] = map(bgr[1], luts[1]);
  bgr[0] = map(bgr[0], luts[2]);
  cv::Mat colour;
  cv::merge(bgr, colour);
  image->colour = colour;
  if (image->layout == raster::BandLayout::kRgbNir) image->nir = map(image->nir, luts[3]);
}

void RadiometricTransform::WriteJson(JsonWriter* json) const {
  JsonWriter& w = *json;
  w.BeginObject();
  w.Key("mode").String(NormaliseModeName(mode));
  w.Key("applied").Bool(applied).Key("samples").Int(samples);
  if (!note.empty()) w.Key("note").String(note);
  w.Key("bands").BeginArray();
  for (const BandTransform& b : bands) {
    w.BeginObject();
    w.Key("band").String(b.band);
    w.Key("median").Double(b.median, 5).Key("iqr").Double(b.iqr, 5);
    w.Key("target_median").Double(b.target_median, 5).Key("target_iqr").Double(b.target_iqr, 5);
    w.Key("gain").Double(b.gain, 6).Key("offset").Double(b.offset, 6);
    w.Key("clamped").Bool(b.clamped);
    w.EndObject();
  }
  w.EndArray();
  w.EndObject();
}

std::string RadiometricTransform::Summary() const {
  if (!applied)
    return StrCat("radiometric normalisation (", NormaliseModeName(mode), "): none, ", note);
  std::string s = StrCat("radiometric normalisation (", NormaliseModeName(mode), "):");
  char buf[160];
  for (const BandTransform& b : bands) {
    std::snprintf(buf,
                  sizeof(buf),
                  " %s x%.3f %+.1f (median %.1f -> %.1f, IQR %.1f -> %.1f%s)",
                  b.band.c_str(),
                  b.gain,
                  b.offset,
                  b.median,
                  b.target_median,
                  b.iqr,
                  b.target_iqr,
                  b.clamped ? ", clamped" : "");
    s += buf;
  }
  return s;
}

RadiometricTransform NormaliseToModel(const Model& model,
                                      raster::Image* image,
                                      const NormaliseOptions& options,
                                      const std::string& what) {
  model.CheckCompatible(image->layout, what);
  const RadiometricTransform t =
      NormalisationFor(model.radiometry, model.layout, MeasureRadiometry(*image, what), options);
  t.Apply(image);
  return t;
}

}  // namespace survey::classify

#include "survey/classify/features.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "survey/util/error.h"

namespace survey::classify {
namespace {

using GaborScratch = FeatureExtractor::GaborScratch;

constexpr double kPi = 3.14159265358979323846;

std::string WavelengthName(double w) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "gabor_%gm", w);
  return buf;
}

// log(1 + x) in place for a CV_32F matrix.
void Log1p(cv::Mat& m) {
  m += 1.0f;
  cv::log(m, m);
}

// GCC vector extensions (see classifier.cc); the helpers are always inlined.
typedef float V8f __attribute__((vector_size(32)));
typedef int V8i __attribute__((vector_size(32)));

// Cube root for t > 0 by exponent division and two Newton steps (relative
// error under 1e-6 on [1e-3, 2]): vectorises, unlike std::cbrt.
inline __attribute__((always_inline)) V8f Cbrt(V8f t) {
  V8i i;
  std::memcpy(&i, &t, sizeof(i));
  i = i / 3 + 709921077;
  V8f y;
  std::memcpy(&y, &i, sizeof(y));
  y = (2.0f * y + t / (y * y)) * (1.0f / 3.0f);
  y = (2.0f * y + t / (y * y)) * (1.0f / 3.0f);
  return y;
}

// CIE f(t) of the Lab definition.
inline __attribute__((always_inline)) V8f LabF(V8f t) {
  const V8f cube = Cbrt(t + 1e-12f);
  const V8f linear = 7.787f * t + 16.0f / 116.0f;
  return t > 0.008856f ? cube : linear;
}

struct SrgbTable {
  float linear[256];
  SrgbTable() {
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      linear[i] = static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
  }
};

// One row of 8-bit BGR (sRGB, D65) to CIELab with OpenCV's 8-bit scaling
// (L * 255 / 100, a + 128, b + 128) as floats, plus L rounded to 8 bits.
// Small tables only (1 KB), so it stays fast when the rest of the pipeline
// has flushed the caches, which OpenCV's 200 KB Lab table does not.
__attribute__((target_clones("avx2", "default"))) void BgrRowToLab(
    const uint8_t* bgr, int n, const float* lin, float* pl, float* pa, float* pb, uint8_t* l8) {
  int x = 0;
  for (; x + 8 <= n; x += 8) {
    float rr[8], gg[8], bb[8];
    for (int k = 0; k < 8; ++k) {
      bb[k] = lin[bgr[3 * (x + k)]];
      gg[k] = lin[bgr[3 * (x + k) + 1]];
      rr[k] = lin[bgr[3 * (x + k) + 2]];
    }
    V8f r, g, b;
    std::memcpy(&r, rr, sizeof(r));
    std::memcpy(&g, gg, sizeof(g));
    std::memcpy(&b, bb, sizeof(b));
    const V8f fx = LabF((0.412453f * r + 0.357580f * g + 0.180423f * b) * (1.0f / 0.950456f));
    const V8f fy = LabF(0.212671f * r + 0.715160f * g + 0.072169f * b);
    const V8f fz = LabF((0.019334f * r + 0.119193f * g + 0.950227f * b) * (1.0f / 1.088754f));
    const V8f l = (116.0f * fy - 16.0f) * (255.0f / 100.0f);
    const V8f la = 500.0f * (fx - fy) + 128.0f;
    const V8f lb = 200.0f * (fy - fz) + 128.0f;
    std::memcpy(pl + x, &l, sizeof(l));
    std::memcpy(pa + x, &la, sizeof(la));
    std::memcpy(pb + x, &lb, sizeof(lb));
  }
  for (; x < n; ++x) {
    const float b = lin[bgr[3 * x]], g = lin[bgr[3 * x + 1]], r = lin[bgr[3 * x + 2]];
    auto f = [](float t) { return t > 0.008856f ? std::cbrt(t) : 7.787f * t + 16.0f / 116.0f; };
    const float fx = f((0.412453f * r + 0.357580f * g + 0.180423f * b) / 0.950456f);
    const float fy = f(0.212671f * r + 0.715160f * g + 0.072169f * b);
    const float fz = f((0.019334f * r + 0.119193f * g + 0.950227f * b) / 1.088754f);
    pl[x] = (116.0f * fy - 16.0f) * (255.0f / 100.0f);
    pa[x] = 500.0f * (fx - fy) + 128.0f;
    pb[x] = 200.0f * (fy - fz) + 128.0f;
  }
  for (x = 0; x < n; ++x) l8[x] = static_cast<uint8_t>(std::min(255.0f, pl[x] + 0.5f));
}

}  // namespace

void BgrToLab(const cv::Mat& bgr, cv::Mat* l, cv::Mat* a, cv::Mat* b, cv::Mat* l8) {
  static const SrgbTable table;
  l8->create(bgr.size(), CV_8UC1);
  for (int r = 0; r < bgr.rows; ++r) {
    BgrRowToLab(bgr.ptr<uint8_t>(r),
                bgr.cols,
                table.linear,
                l->ptr<float>(r),
                a->ptr<float>(r),
                b->ptr<float>(r),
                l8->ptr<uint8_t>(r));
  }
}

namespace {

// Pads a CV_32F image by `r` pixels on every side, reflecting (101).
void PadReflect(const cv::Mat& src, int r, cv::Mat* dst) {
  cv::copyMakeBorder(src, *dst, r, r, r, r, cv::BORDER_REFLECT_101);
}

// Separable complex Gabor filter bank at one decimation level (see header for
// the factorisation): energy |g_o * L|^2 per orientation o, every filter made
// zero-mean. Row pass: Rc = L * (G cos ux), Rs = L * (G sin ux); column pass:
// Re = Rc*Cy - Rs*Sy, Im = Rc*Sy + Rs*Cy, both fused into one loop each.
void GaborEnergies(const cv::Mat& level,
                   double wavelength_px,
                   int orientations,
                   GaborScratch* s,
                   std::vector<cv::Mat>* energies) {
  const double sigma = 0.5 * wavelength_px;
  const int radius = static_cast<int>(std::ceil(2.5 * sigma));
  const int n = 2 * radius + 1;
  const double k = 2.0 * kPi / wavelength_px;
  std::vector<float> gauss(n);
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = i - radius;
    gauss[i] = static_cast<float>(std::exp(-0.5 * x * x / (sigma * sigma)));
    sum += gauss[i];
  }
  for (float& g : gauss) g = static_cast<float>(g / sum);

  const int w = level.cols, h = level.rows;
  PadReflect(level, radius, &s->padded);
  // Gaussian blur of the level, for the DC correction (separable, in place
  // through the same row/column machinery).
  s->rc.create(h + 2 * radius, w, CV_32F);
  s->rs.create(h + 2 * radius, w, CV_32F);
  s->blur.create(h, w, CV_32F);
  energies->resize(orientations);
  std::vector<float> cx(n), sx(n), cy(n), sy(n);
  for (int o = -1; o < orientations; ++o) {
    // o == -1: the plain Gaussian (blur for DC correction).
    const double theta = kPi * std::max(o, 0) / orientations;
    const double u = o < 0 ? 0.0 : k * std::cos(theta);
    const double v = o < 0 ? 0.0 : k * std::sin(theta);
    double dc_cx = 0, dc_sx = 0, dc_cy = 0, dc_sy = 0;
    for (int i = 0; i < n; ++i) {
      const double x = i - radius;
      cx[i] = gauss[i] * static_cast<float>(std::cos(u * x));
      sx[i] = gauss[i] * static_cast<float>(std::sin(u * x));
      cy[i] = gauss[i] * static_cast<float>(std::cos(v * x));
      sy[i] = gauss[i] * static_cast<float>(std::sin(v * x));
      dc_cx += cx[i];
      dc_sx += sx[i];
      dc_cy += cy[i];
      dc_sy += sy[i];
    }
    // Row pass over all padded rows.
    for (int y = 0; y < h + 2 * radius; ++y) {
      const float* __restrict in = s->padded.ptr<float>(y);
      float* __restrict oc = s->rc.ptr<float>(y);
      float* __restrict os = s->rs.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        oc[x] = 0.0f;
        os[x] = 0.0f;
      }
      for (int t = 0; t < n; ++t) {
        const float kc = cx[t], ks = sx[t];
        const float* __restrict src = in + t;
        for (int x = 0; x < w; ++x) {
          oc[x] += kc * src[x];
          os[x] += ks * src[x];
        }
      }
    }
    if (o < 0) {
      for (int y = 0; y < h; ++y) {
        float* __restrict out = s->blur.ptr<float>(y);
        for (int x = 0; x < w; ++x) out[x] = 0.0f;
        for (int t = 0; t < n; ++t) {
          const float kc = cy[t];
          const float* __restrict a = s->rc.ptr<float>(y + t);
          for (int x = 0; x < w; ++x) out[x] += kc * a[x];
        }
      }
      continue;
    }
    const float k_re = static_cast<float>(dc_cx * dc_cy - dc_sx * dc_sy);
    const float k_im = static_cast<float>(dc_cx * dc_sy + dc_sx * dc_cy);
    cv::Mat& e = (*energies)[o];
    e.create(h, w, CV_32F);
    s->re.resize(w);
    s->im.resize(w);
    for (int y = 0; y < h; ++y) {
      float* __restrict re = s->re.data();
      float* __restrict im = s->im.data();
      const float* __restrict bl = s->blur.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        re[x] = -k_re * bl[x];
        im[x] = -k_im * bl[x];
      }
      for (int t = 0; t < n; ++t) {
        const float kc = cy[t], ks = sy[t];
        const float* __restrict a = s->rc.ptr<float>(y + t);
        const float* __restrict b = s->rs.ptr<float>(y + t);
        for (int x = 0; x < w; ++x) {
          re[x] += kc * a[x] - ks * b[x];
          im[x] += ks * a[x] + kc * b[x];
        }
      }
      float* __restrict out = e.ptr<float>(y);
      for (int x = 0; x < w; ++x) out[x] = re[x] * re[x] + im[x] * im[x];
    }
  }
}

}  // namespace

void FeatureOptions::Check() const {
  if (!(variance_window_m > 0.0 && variance_window_m <= 50.0)) {
    throw OptionError(StrCat("variance_window_m must be in (0, 50], got ", variance_window_m));
  }
  if (gabor_wavelengths_m.empty() || gabor_wavelengths_m.size() > 4) {
    throw OptionError("gabor_wavelengths_m must have 1 to 4 values");
  }
  for (double w : gabor_wavelengths_m) {
    if (!(w > 0.0 && w <= 200.0)) {
      throw OptionError(StrCat("gabor wavelength must be in (0, 200] m, got ", w));
    }
  }
  if (gabor_orientations < 2 || gabor_orientations > 8) {
    throw OptionError(StrCat("gabor_orientations must be in [2, 8], got ", gabor_orientations));
  }
}

std::vector<std::string> FeatureNames(const FeatureOptions& options,
                                      raster::BandLayout layout,
                                      int* intensity_count) {
  std::vector<std::string> names;
  if (layout == raster::BandLayout::kGray) {
    names = {"L", "log_var_L"};
  } else {
    names = {"L", "a", "b", "log_var_L"};
    if (layout == raster::BandLayout::kRgbNir) names.push_back("ndvi");
  }
  if (intensity_count) *intensity_count = static_cast<int>(names.size());
  for (double w : options.gabor_wavelengths_m) names.push_back(WavelengthName(w));
  names.push_back("gabor_aniso");
  return names;
}

FeatureExtractor::FeatureExtractor(const FeatureOptions& options) : options_(options) {
  options_.Check();
}

void FeatureExtractor::Compute(const raster::Image& image, double gsd_m, FeatureStack* out) {
  SURVEY_CHECK(out != nullptr);
  if (!(gsd_m > 0.0)) throw OptionError(StrCat("GSD must be positive, got ", gsd_m));
  SURVEY_CHECK(!image.colour.empty());
  const cv::Size size = image.colour.size();
  out->names = FeatureNames(options_, image.layout, &out->intensity_count);
  const int d = static_cast<int>(out->names.size());
  out->planes.resize(d);
  for (auto& p : out->planes) p.create(size, CV_32F);

  // Colour: 8-bit L (kept for the texture features) and float planes.
  int next = 0;
  if (image.layout == raster::BandLayout::kGray) {
    l8_ = image.colour;
    image.colour.convertTo(out->planes[next++], CV_32F);
  } else {
    BgrToLab(image.colour, &out->planes[0], &out->planes[1], &out->planes[2], &l8_);
    next = 3;
  }

  // Local variance of L over the window: E[L^2] - E[L]^2 from box filters of
  // the 8-bit plane, then log(1 + var).
  int win = static_cast<int>(std::lround(options_.variance_window_m / gsd_m));
  win = std::max(3, win | 1);
  const int smallest = std::min(size.width, size.height);
  if (win > smallest) win = std::max(1, (smallest - 1) | 1);
  cv::boxFilter(
      l8_, mean_, CV_32F, cv::Size(win, win), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
  cv::sqrBoxFilter(
      l8_, mean2_, CV_32F, cv::Size(win, win), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
  cv::Mat& var = out->planes[next++];
  for (int r = 0; r < size.height; ++r) {
    const float* __restrict m = mean_.ptr<float>(r);
    const float* __restrict m2 = mean2_.ptr<float>(r);
    float* __restrict v = var.ptr<float>(r);
    for (int c = 0; c < size.width; ++c) v[c] = std::max(m2[c] - m[c] * m[c], 0.0f) + 1.0f;
  }
  cv::log(var, var);

  if (image.layout == raster::BandLayout::kRgbNir) {
    SURVEY_CHECK(!image.nir.empty());
    cv::Mat nir, red, den;
    image.nir.convertTo(nir, CV_32F);
    cv::extractChannel(image.colour, red, 2);
    red.convertTo(red, CV_32F);
    cv::add(nir, red, den);
    den += 1.0f;
    cv::subtract(nir, red, nir);
    cv::divide(nir, den, out->planes[next++]);
  }
  SURVEY_CHECK(next == out->intensity_count);

  // Gabor energies on a pyramid of L: each wavelength at the level that brings
  // it to 3-6 pixels.
  // Levels are rebuilt per call (the image changes) into kept buffers.
  if (gabor_level_.empty()) gabor_level_.resize(1);
  l8_.convertTo(gabor_level_[0], CV_32F);
  size_t levels_built = 1;
  for (size_t wi = 0; wi < options_.gabor_wavelengths_m.size(); ++wi) {
    const double wavelength_px = options_.gabor_wavelengths_m[wi] / gsd_m;
    if (wavelength_px < 2.5) {
      throw IncompatibleError(StrCat("Gabor wavelength ",
                                     options_.gabor_wavelengths_m[wi],
                                     " m is under 2.5 pixels at a GSD of ",
                                     gsd_m,
                                     " m: the model suits imagery of at most ",
                                     options_.gabor_wavelengths_m[wi] / 2.5,
                                     " m per pixel (train one with longer wavelengths)"));
    }
    size_t level = 0;
    double lambda = wavelength_px;
    while (lambda >= 6.0 && gabor_level_[level].cols >= 32 && gabor_level_[level].rows >= 32) {
      if (level + 1 >= levels_built) {
        if (level + 1 >= gabor_level_.size()) gabor_level_.emplace_back();
        cv::pyrDown(gabor_level_[level], gabor_level_[level + 1]);
        levels_built = level + 2;
      }
      ++level;
      lambda *= 0.5;
    }
    std::vector<cv::Mat>& energies = energies_;
    GaborEnergies(gabor_level_[level], lambda, options_.gabor_orientations, &scratch_, &energies);
    const int smooth = std::max(3, static_cast<int>(std::lround(lambda)) | 1);
    for (auto& e : energies) {
      cv::boxFilter(
          e, e, CV_32F, cv::Size(smooth, smooth), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
    }
    cv::Mat& mean_energy = scratch_.mean;
    energies[0].copyTo(mean_energy);
    for (size_t o = 1; o < energies.size(); ++o) mean_energy += energies[o];
    mean_energy *= 1.0 / static_cast<double>(energies.size());
    Log1p(mean_energy);
    cv::resize(mean_energy, out->planes[next++], size, 0, 0, cv::INTER_LINEAR);
    if (wi == 0) {
      cv::Mat& emax = scratch_.emax;
      cv::Mat& emin = scratch_.emin;
      energies[0].copyTo(emax);
      energies[0].copyTo(emin);
      for (size_t o = 1; o < energies.size(); ++o) {
        cv::max(emax, energies[o], emax);
        cv::min(emin, energies[o], emin);
      }
      emax += 1.0f;
      emin += 1.0f;
      cv::divide(emax, emin, aniso_);
      cv::log(aniso_, aniso_);
    }
  }
  // The anisotropy plane comes last.
  cv::resize(aniso_, out->planes[next++], size, 0, 0, cv::INTER_LINEAR);
  SURVEY_CHECK(next == d);
}

}  // namespace survey::classify

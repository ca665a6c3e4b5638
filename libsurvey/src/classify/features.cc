#include "survey/classify/features.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "survey/util/error.h"

namespace survey::classify {
namespace {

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

// Separable complex Gabor filter bank at one decimation level: energy per
// orientation (see header for the factorisation).
void GaborEnergies(const cv::Mat& level, double wavelength_px, int orientations,
                   std::vector<cv::Mat>* energies) {
  const double sigma = 0.5 * wavelength_px;
  const int radius = static_cast<int>(std::ceil(2.5 * sigma));
  const int n = 2 * radius + 1;
  const double k = 2.0 * kPi / wavelength_px;
  cv::Mat gauss(1, n, CV_32F);
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = i - radius;
    gauss.at<float>(i) = static_cast<float>(std::exp(-0.5 * x * x / (sigma * sigma)));
    sum += gauss.at<float>(i);
  }
  gauss /= sum;
  auto modulated = [&](double freq, bool sine) {
    cv::Mat kern(1, n, CV_32F);
    for (int i = 0; i < n; ++i) {
      const double x = i - radius;
      kern.at<float>(i) =
          gauss.at<float>(i) * static_cast<float>(sine ? std::sin(freq * x) : std::cos(freq * x));
    }
    return kern;
  };
  const cv::Mat one = cv::Mat::ones(1, 1, CV_32F);
  energies->resize(orientations);
  // The truncated kernels keep a small DC response K (complex); subtracting
  // K times the Gaussian-blurred level makes every filter zero-mean, so flat
  // areas give exactly zero energy at any brightness.
  cv::Mat blurred;
  cv::sepFilter2D(level, blurred, CV_32F, gauss, gauss.t(), cv::Point(-1, -1), 0,
                  cv::BORDER_REFLECT);
  cv::Mat rc, rs, a, b, re, im;
  for (int o = 0; o < orientations; ++o) {
    const double theta = kPi * o / orientations;
    const double u = k * std::cos(theta);
    const double v = k * std::sin(theta);
    const bool has_u = std::abs(u) > 1e-9;
    const bool has_v = std::abs(v) > 1e-9;
    // Row pass: Rc = L * (G cos ux), Rs = L * (G sin ux).
    cv::sepFilter2D(level, rc, CV_32F, modulated(u, false), one, cv::Point(-1, -1), 0,
                    cv::BORDER_REFLECT);
    if (has_u) {
      cv::sepFilter2D(level, rs, CV_32F, modulated(u, true), one, cv::Point(-1, -1), 0,
                      cv::BORDER_REFLECT);
    }
    // Column pass: Re = Rc*Cy - Rs*Sy, Im = Rc*Sy + Rs*Cy.
    const cv::Mat cy = modulated(v, false).t();
    const cv::Mat sy = modulated(v, true).t();
    cv::sepFilter2D(rc, re, CV_32F, one, cy, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
    if (has_v) {
      cv::sepFilter2D(rc, im, CV_32F, one, sy, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
    } else {
      im = cv::Mat::zeros(level.size(), CV_32F);
    }
    if (has_u) {
      cv::sepFilter2D(rs, b, CV_32F, one, cy, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
      im += b;
      if (has_v) {
        cv::sepFilter2D(rs, a, CV_32F, one, sy, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
        re -= a;
      }
    }
    {
      const cv::Mat cx = modulated(u, false), sx = modulated(u, true);
      const double dc_cx = cv::sum(cx)[0], dc_sx = cv::sum(sx)[0];
      const double dc_cy = cv::sum(cy)[0], dc_sy = cv::sum(sy)[0];
      const double k_re = dc_cx * dc_cy - dc_sx * dc_sy;
      const double k_im = dc_cx * dc_sy + dc_sx * dc_cy;
      cv::scaleAdd(blurred, -k_re, re, re);
      cv::scaleAdd(blurred, -k_im, im, im);
    }
    cv::Mat& e = (*energies)[o];
    cv::multiply(re, re, e);
    cv::multiply(im, im, a);
    e += a;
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

std::vector<std::string> FeatureNames(const FeatureOptions& options, raster::BandLayout layout,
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

  // Colour.
  int next = 0;
  if (image.layout == raster::BandLayout::kGray) {
    image.colour.convertTo(out->planes[next++], CV_32F);
  } else {
    cv::cvtColor(image.colour, lab_, cv::COLOR_BGR2Lab);
    std::vector<cv::Mat> lab_planes;
    cv::split(lab_, lab_planes);
    for (int c = 0; c < 3; ++c) lab_planes[c].convertTo(out->planes[next++], CV_32F);
  }
  const cv::Mat& l = out->planes[0];

  // Local variance of L, box filters over the window.
  int win = static_cast<int>(std::lround(options_.variance_window_m / gsd_m));
  win = std::max(3, win | 1);
  if (win > std::min(size.width, size.height)) win = std::max(1, std::min(size.width, size.height) | 1);
  cv::boxFilter(l, mean_, CV_32F, cv::Size(win, win), cv::Point(-1, -1), true,
                cv::BORDER_REFLECT);
  cv::multiply(l, l, l2_);
  cv::boxFilter(l2_, mean2_, CV_32F, cv::Size(win, win), cv::Point(-1, -1), true,
                cv::BORDER_REFLECT);
  cv::Mat& var = out->planes[next++];
  cv::multiply(mean_, mean_, var);
  cv::subtract(mean2_, var, var);
  cv::max(var, 0.0f, var);
  Log1p(var);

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

  // Gabor energies on a pyramid of L.
  gabor_level_.resize(1);
  gabor_level_[0] = l;
  std::vector<cv::Mat> energies;
  cv::Mat mean_energy, lo;
  for (size_t wi = 0; wi < options_.gabor_wavelengths_m.size(); ++wi) {
    const double wavelength_px = options_.gabor_wavelengths_m[wi] / gsd_m;
    if (wavelength_px < 2.5) {
      throw OptionError(StrCat("Gabor wavelength ", options_.gabor_wavelengths_m[wi],
                               " m is under 2.5 pixels at a GSD of ", gsd_m,
                               " m: use longer wavelengths for this imagery"));
    }
    size_t level = 0;
    double lambda = wavelength_px;
    while (lambda >= 8.0 && gabor_level_[level].cols >= 32 && gabor_level_[level].rows >= 32) {
      if (level + 1 >= gabor_level_.size()) {
        gabor_level_.emplace_back();
        cv::pyrDown(gabor_level_[level], gabor_level_[level + 1]);
      }
      ++level;
      lambda *= 0.5;
    }
    GaborEnergies(gabor_level_[level], lambda, options_.gabor_orientations, &energies);
    const int smooth = std::max(3, static_cast<int>(std::lround(lambda)) | 1);
    for (auto& e : energies) {
      cv::boxFilter(e, e, CV_32F, cv::Size(smooth, smooth), cv::Point(-1, -1), true,
                    cv::BORDER_REFLECT);
    }
    mean_energy = energies[0].clone();
    for (size_t o = 1; o < energies.size(); ++o) mean_energy += energies[o];
    mean_energy *= 1.0 / static_cast<double>(energies.size());
    Log1p(mean_energy);
    cv::resize(mean_energy, out->planes[next++], size, 0, 0, cv::INTER_LINEAR);
    if (wi == 0) {
      cv::Mat emax = energies[0].clone(), emin = energies[0].clone();
      for (size_t o = 1; o < energies.size(); ++o) {
        cv::max(emax, energies[o], emax);
        cv::min(emin, energies[o], emin);
      }
      emax += 1.0f;
      emin += 1.0f;
      cv::divide(emax, emin, lo);
      cv::log(lo, lo);
      // Written last (after all wavelengths).
      aniso_ = lo.clone();
    }
  }
  cv::resize(aniso_, out->planes[next++], size, 0, 0, cv::INTER_LINEAR);
  SURVEY_CHECK(next == d);
}

}  // namespace survey::classify

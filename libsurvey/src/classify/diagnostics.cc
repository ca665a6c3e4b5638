#include "survey/classify/diagnostics.h"

#include <cstdint>
#include <cstdio>

#include "survey/util/json_writer.h"

namespace survey::classify {

Diagnostics Diagnose(const Model& model,
                     const raster::Image& image,
                     double gsd_m,
                     const cv::Mat& labels,
                     const AdaptReport* adaptation) {
  Diagnostics d;
  d.adaptation = adaptation;
  int64_t counts[256] = {0};
  for (int r = 0; r < labels.rows; ++r) {
    const uint8_t* p = labels.ptr<uint8_t>(r);
    for (int c = 0; c < labels.cols; ++c) ++counts[p[c]];
  }
  const int64_t valid = static_cast<int64_t>(labels.total()) - counts[kNodata];
  const double den = valid > 0 ? static_cast<double>(valid) : 1.0;
  for (ClassCode c : kClasses) d.fractions.emplace_back(c, counts[c] / den);
  d.unclassified = counts[kUnclassified] / den;
  if (adaptation && adaptation->applied) {
    d.domain = adaptation->domain_after;
  } else if (adaptation) {
    d.domain = adaptation->domain_before;
  } else {
    AdaptSample sample;
    SampleFeatures(model, image, gsd_m, 8192, &sample);
    d.domain = DiagnoseDomain(model, sample);
  }
  return d;
}

double Diagnostics::Fraction(ClassCode code) const {
  for (const auto& [c, f] : fractions) {
    if (c == code) return f;
  }
  return 0.0;
}

std::string Diagnostics::Json() const {
  JsonWriter w(2);
  w.BeginObject();
  w.Key("class_fractions").BeginObject();
  for (const auto& [c, f] : fractions) w.Key(ClassName(c)).Double(f, 4);
  w.Key("unclassified").Double(unclassified, 4);
  w.EndObject();
  w.Key("domain");
  domain.WriteJson(&w);
  if (normalisation) {
    w.Key("normalisation");
    normalisation->WriteJson(&w);
  }
  if (adaptation) {
    w.Key("adaptation");
    adaptation->WriteJson(&w);
  }
  w.EndObject();
  return w.str();
}

std::string Diagnostics::Summary() const {
  std::string s = "classes";
  for (const auto& [c, f] : fractions) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), " %s %.1f%%", ClassName(c), 100.0 * f);
    s += buf;
  }
  char buf[160];
  std::snprintf(buf,
                sizeof(buf),
                ", unclassified %.1f%%; out of domain (median d2 / chi-square median):",
                100.0 * unclassified);
  s += buf;
  for (const auto& c : domain.classes) {
    std::snprintf(buf, sizeof(buf), " %s x%.1f", ClassName(c.code), c.domain_ratio);
    s += buf;
  }
  return s;
}

}  // namespace survey::classify

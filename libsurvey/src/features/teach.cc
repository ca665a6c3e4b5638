#include "survey/features/teach.h"

#include <opencv2/imgproc.hpp>

#include <cstdio>

#include "survey/classify/classifier.h"
#include "survey/roads/thinning.h"
#include "survey/util/error.h"

namespace survey::features {

void TeachOptions::Check() const {
  if (rounds < 1 || rounds > 5) {
    throw OptionError(StrCat("teach rounds must be in [1, 5], got ", rounds));
  }
  if (!(min_width_m > 0.0 && min_width_m <= 50.0)) {
    throw OptionError(StrCat("teach min width must be in (0, 50] m, got ", min_width_m));
  }
  if (!(max_width_m >= min_width_m && max_width_m <= 100.0)) {
    throw OptionError(StrCat("teach max width must be in [min width, 100] m, got ", max_width_m));
  }
  if (!(min_length_m >= 0.0 && min_length_m <= 10000.0)) {
    throw OptionError(StrCat("teach min length must be in [0, 10000] m, got ", min_length_m));
  }
  if (!(max_edge_ratio >= 1.0 && max_edge_ratio <= 100.0)) {
    throw OptionError(StrCat("teach max edge ratio must be in [1, 100], got ", max_edge_ratio));
  }
  if (!(far_m > 0.0 && far_m <= 500.0)) {
    throw OptionError(StrCat("teach far distance must be in (0, 500] m, got ", far_m));
  }
  if (!(min_road_fraction >= 0.0 && min_road_fraction < 0.5)) {
    throw OptionError("teach min road fraction must be in [0, 0.5)");
  }
  adapt.Check();
}

cv::Mat ConfidentRoad(const roads::FilterResult& filter,
                      double gsd_m,
                      const TeachOptions& options,
                      int* components) {
  SURVEY_CHECK(gsd_m > 0.0);
  const cv::Mat& labels = filter.components_image;
  const size_t n = filter.components.size() + 1;
  // Per component: pixels in the kept mask, skeleton pixels and edge
  // pixels (a 4-neighbour off the mask).
  std::vector<int64_t> area(n, 0), skeleton(n, 0), edge(n, 0);
  const cv::Mat thin = roads::Thin(filter.road_mask);
  const cv::Mat& mask = filter.road_mask;
  for (int y = 0; y < labels.rows; ++y) {
    const int* c = labels.ptr<int>(y);
    const uint8_t* m = mask.ptr<uint8_t>(y);
    const uint8_t* up = mask.ptr<uint8_t>(std::max(0, y - 1));
    const uint8_t* down = mask.ptr<uint8_t>(std::min(labels.rows - 1, y + 1));
    const uint8_t* s = thin.ptr<uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (c[x] <= 0 || !m[x]) continue;
      ++area[c[x]];
      skeleton[c[x]] += s[x] != 0;
      edge[c[x]] +=
          !up[x] || !down[x] || (x > 0 && !m[x - 1]) || (x + 1 < labels.cols && !m[x + 1]);
    }
  }
  std::vector<uint8_t> keep(n, 0);
  int count = 0;
  for (const roads::RoadComponent& rc : filter.components) {
    if (rc.verdict != roads::ComponentVerdict::kRoad) continue;
    const int64_t sk = skeleton[rc.label];
    if (sk == 0) continue;
    const double width_m = static_cast<double>(area[rc.label]) / static_cast<double>(sk) * gsd_m;
    const double length_m = static_cast<double>(sk) * gsd_m;
    // A road's two kerbs are about twice its centreline long; a ragged
    // region (a lawn between trees and houses) has far more edge.
    const double edge_ratio = static_cast<double>(edge[rc.label]) / static_cast<double>(sk);
    if (width_m >= options.min_width_m && width_m <= options.max_width_m &&
        length_m >= options.min_length_m && edge_ratio <= options.max_edge_ratio) {
      keep[rc.label] = 1;
      ++count;
    }
  }
  cv::Mat out = cv::Mat::zeros(labels.size(), CV_8UC1);
  for (int y = 0; y < labels.rows; ++y) {
    const int* c = labels.ptr<int>(y);
    const uint8_t* m = filter.road_mask.ptr<uint8_t>(y);
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) o[x] = (c[x] > 0 && m[x] && keep[c[x]]) ? 255 : 0;
  }
  if (components) *components = count;
  return out;
}

classify::Model TeachFromStructure(const classify::Model& model,
                                   const raster::Image& image,
                                   double gsd_m,
                                   const roads::FilterOptions& filter_options,
                                   const TeachOptions& options_in,
                                   TeachReport* report) {
  const TeachOptions& options = options_in;
  options.Check();
  TeachReport local;
  TeachReport& rep = report ? *report : local;
  rep = TeachReport();
  classify::Model current = model;
  cv::Mat labels;
  for (int round = 0; round < options.rounds; ++round) {
    TeachRound tr;
    classify::ImageClassifier(current).Classify(image, gsd_m, &labels);
    const int64_t valid = cv::countNonZero(labels != classify::kNodata);
    const int64_t road_px = cv::countNonZero(labels == classify::kRoad);
    tr.road_fraction_before = valid > 0 ? static_cast<double>(road_px) / valid : 0.0;
    const roads::FilterResult filter = roads::FilterRoads(labels, gsd_m, filter_options);
    const cv::Mat road = ConfidentRoad(filter, gsd_m, options, &tr.components);
    // Distance of every pixel to the nearest confident road pixel.
    cv::Mat dist;
    cv::distanceTransform(~road, dist, cv::DIST_L2, cv::DIST_MASK_3);
    cv::Mat allowed = cv::Mat::zeros(labels.size(), CV_8UC1);
    allowed.setTo(classify::kNotRoad, dist > options.far_m / gsd_m);
    allowed.setTo(classify::ClassBit(classify::kRoad), road);
    allowed.setTo(0, labels == classify::kNodata);
    tr.confident_road_px = cv::countNonZero(allowed == classify::ClassBit(classify::kRoad));
    tr.not_road_px = cv::countNonZero(allowed == classify::kNotRoad);
    if (valid == 0 || static_cast<double>(tr.confident_road_px) <
                          options.min_road_fraction * static_cast<double>(valid)) {
      char buf[200];
      std::snprintf(buf,
                    sizeof(buf),
                    "teaching round %d found too little road-shaped road (%.2f%% of the pixels, "
                    "%.2f%% needed)",
                    round + 1,
                    valid > 0 ? 100.0 * tr.confident_road_px / valid : 0.0,
                    100.0 * options.min_road_fraction);
      rep.rounds.push_back(tr);
      rep.warning = buf;
      return model;
    }
    const classify::Model next =
        classify::AdaptToImage(model, image, gsd_m, options.adapt, &tr.adaptation, allowed);
    const bool refused = !tr.adaptation.applied;
    rep.rounds.push_back(tr);
    if (refused) {
      rep.warning = StrCat("teaching round ", round + 1, ": ", tr.adaptation.warning);
      return model;
    }
    current = next;
  }
  rep.applied = true;
  if (!current.training_sources.empty())
    current.training_sources.back() =
        StrCat("taught by road structure (", options.rounds, " rounds) on the classified imagery");
  return current;
}

void TeachReport::WriteJson(JsonWriter* json) const {
  json->BeginObject();
  json->Key("applied").Bool(applied).Key("warning").String(warning);
  json->Key("rounds").BeginArray();
  for (const TeachRound& r : rounds) {
    json->BeginObject();
    json->Key("road_fraction_before").Double(r.road_fraction_before, 4);
    json->Key("confident_road_px").Int(r.confident_road_px);
    json->Key("not_road_px").Int(r.not_road_px);
    json->Key("components").Int(r.components);
    json->Key("adaptation");
    r.adaptation.WriteJson(json);
    json->EndObject();
  }
  json->EndArray();
  json->EndObject();
}

std::string TeachReport::Summary() const {
  std::string s = applied ? "taught by structure:" : "not taught:";
  for (size_t i = 0; i < rounds.size(); ++i) {
    const TeachRound& r = rounds[i];
    char buf[200];
    std::snprintf(buf,
                  sizeof(buf),
                  " round %zu road %.1f%% of the pixels, %d road-shaped components (%lld px), "
                  "%lld px far from them%s;",
                  i + 1,
                  100.0 * r.road_fraction_before,
                  r.components,
                  static_cast<long long>(r.confident_road_px),
                  static_cast<long long>(r.not_road_px),
                  r.adaptation.applied ? "" : " (refused)");
    s += buf;
  }
  if (!s.empty() && s.back() == ';') s.pop_back();
  if (!warning.empty()) s += " (" + warning + ")";
  return s;
}

}  // namespace survey::features

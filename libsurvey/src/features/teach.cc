#include "survey/features/teach.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>

#include "survey/classify/classifier.h"
#include "survey/classify/weak_labels.h"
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
  if (retrain_samples < 1000 || retrain_samples > 100000000) {
    throw OptionError(
        StrCat("teach retrain samples must be in [1000, 1e8], got ", retrain_samples));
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

cv::Mat RoadShapedOfClass(const cv::Mat& labels,
                          classify::ClassCode code,
                          double gsd_m,
                          const roads::FilterOptions& filter_options,
                          const TeachOptions& options,
                          int* components) {
  cv::Mat as_road = labels;
  if (code != classify::kRoad) {
    as_road = labels.clone();
    as_road.setTo(classify::kBackground, labels == classify::kRoad);
    as_road.setTo(classify::kRoad, labels == code);
  }
  return ConfidentRoad(
      roads::FilterRoads(as_road, gsd_m, filter_options), gsd_m, options, components);
}

namespace {

// Far pixels (not road), confident road (road), unknown elsewhere and on
// nodata: the ClassBit sets of a round.
cv::Mat AllowedClasses(const cv::Mat& labels,
                       const cv::Mat& road,
                       double gsd_m,
                       const TeachOptions& options) {
  cv::Mat dist;
  cv::distanceTransform(~road, dist, cv::DIST_L2, cv::DIST_MASK_3);
  cv::Mat allowed = cv::Mat::zeros(labels.size(), CV_8UC1);
  allowed.setTo(classify::kNotRoad, dist > options.far_m / gsd_m);
  allowed.setTo(classify::ClassBit(classify::kRoad), road);
  allowed.setTo(0, labels == classify::kNodata);
  return allowed;
}

std::string TooLittleRoad(int round, int64_t road_px, int64_t valid, double needed) {
  char buf[200];
  std::snprintf(buf,
                sizeof(buf),
                "teaching round %d found too little road-shaped road (%.2f%% of the pixels, "
                "%.2f%% needed)",
                round + 1,
                valid > 0 ? 100.0 * static_cast<double>(road_px) / static_cast<double>(valid) : 0.0,
                100.0 * needed);
  return buf;
}

// Self-training (teach.h): per round the most road-shaped class other than
// greenery and water seeds a weak-label retraining; the most road-shaped
// road class of all the models seen is kept.
classify::Model SelfTrain(const classify::Model& model,
                          const raster::Image& image,
                          double gsd_m,
                          const roads::FilterOptions& filter_options,
                          const TeachOptions& options,
                          TeachReport* rep) {
  rep->self_trained = true;
  std::vector<classify::ClassCode> seeds;
  for (const classify::ClassModel& c : model.classes) {
    if (c.code == classify::kGreenery || c.code == classify::kWater) continue;
    if (std::find(seeds.begin(), seeds.end(), c.code) == seeds.end()) seeds.push_back(c.code);
  }
  classify::WeakLabelOptions weak;
  weak.far_m = options.far_m;
  weak.max_samples_per_class = options.retrain_samples;
  classify::Model current = model, best = model;
  double best_share = -1.0;
  std::vector<double> given_fraction;  // per kClasses, under the given model
  cv::Mat labels;
  for (int round = 0; round <= options.rounds; ++round) {
    classify::ImageClassifier(current).Classify(image, gsd_m, &labels);
    const int64_t valid = cv::countNonZero(labels != classify::kNodata);
    const double min_px = options.min_road_fraction * static_cast<double>(valid);
    // Per seed class: its road-shaped pixels and their share of the class.
    cv::Mat seed_road;
    TeachRound tr;
    double seed_share = -1.0, road_share = 0.0;
    int64_t road_shaped_road = 0;
    for (classify::ClassCode code : seeds) {
      int components = 0;
      cv::Mat shaped = RoadShapedOfClass(labels, code, gsd_m, filter_options, options, &components);
      const int64_t px = cv::countNonZero(shaped);
      const int64_t of_class = cv::countNonZero(labels == code);
      const double share =
          of_class > 0 ? static_cast<double>(px) / static_cast<double>(of_class) : 0.0;
      if (code == classify::kRoad) {
        road_share = share;
        road_shaped_road = px;
      }
      if (static_cast<double>(px) >= min_px && share > seed_share) {
        seed_share = share;
        seed_road = shaped;
        tr.seed_class = code;
        tr.components = components;
      }
    }
    // The model classified here is a candidate (the given one at round 0),
    // unless a class the given model found (min_class_mass of the pixels)
    // has collapsed under half that (the adaptation's safeguard).
    std::vector<double> fraction;
    for (classify::ClassCode code : classify::kClasses) {
      const int64_t px = cv::countNonZero(labels == code);
      fraction.push_back(valid > 0 ? static_cast<double>(px) / static_cast<double>(valid) : 0.0);
    }
    if (round == 0) given_fraction = fraction;
    bool collapsed = false;
    for (size_t c = 0; c < fraction.size(); ++c) {
      collapsed |= given_fraction[c] >= options.adapt.min_class_mass &&
                   fraction[c] < 0.5 * options.adapt.min_class_mass;
    }
    if (collapsed) ++rep->collapsed_rounds;
    if (!collapsed && static_cast<double>(road_shaped_road) >= min_px && road_share > best_share) {
      best_share = road_share;
      best = current;
      rep->kept_round = round;
    }
    if (round == options.rounds) {
      rep->last_road_shape_share = road_share;
      break;
    }
    tr.road_shape_share = road_share;
    tr.road_fraction_before =
        valid > 0 ? static_cast<double>(cv::countNonZero(labels == classify::kRoad)) / valid : 0.0;
    if (seed_road.empty()) {
      rep->rounds.push_back(tr);
      if (round == 0) {
        rep->warning = TooLittleRoad(round, 0, valid, options.min_road_fraction);
        return model;
      }
      break;  // keep the best so far
    }
    classify::WeakImage w;
    w.image = image;
    w.gsd_m = gsd_m;
    w.allowed = AllowedClasses(labels, seed_road, gsd_m, options);
    w.source = "the classified imagery";
    tr.confident_road_px = cv::countNonZero(w.allowed == classify::ClassBit(classify::kRoad));
    tr.not_road_px = cv::countNonZero(w.allowed == classify::kNotRoad);
    rep->rounds.push_back(tr);
    try {
      current = classify::TrainFromWeakLabels(current, {w}, weak);
    } catch (const InputError& e) {
      if (round == 0) {
        rep->warning = StrCat("teaching round 1: retraining refused: ", e.what());
        return model;
      }
      break;
    }
  }
  if (rep->kept_round == 0) {
    char buf[200];
    std::snprintf(buf,
                  sizeof(buf),
                  "self-training made the road class no more road-shaped than the model's "
                  "(%.1f%% of its pixels road-shaped)",
                  100.0 * std::max(0.0, best_share));
    rep->warning = buf;
    return model;
  }
  rep->applied = true;
  best.training_sources.push_back(StrCat("self-trained by road structure (round ",
                                         rep->kept_round,
                                         " of ",
                                         options.rounds,
                                         ") on the classified imagery"));
  return best;
}

}  // namespace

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
  if (options.retrain) return SelfTrain(model, image, gsd_m, filter_options, options, &rep);
  classify::Model current = model;
  cv::Mat labels;
  for (int round = 0; round < options.rounds; ++round) {
    TeachRound tr;
    classify::ImageClassifier(current).Classify(image, gsd_m, &labels);
    const int64_t valid = cv::countNonZero(labels != classify::kNodata);
    const int64_t road_px = cv::countNonZero(labels == classify::kRoad);
    tr.road_fraction_before = valid > 0 ? static_cast<double>(road_px) / valid : 0.0;
    const cv::Mat road =
        RoadShapedOfClass(labels, classify::kRoad, gsd_m, filter_options, options, &tr.components);
    const cv::Mat allowed = AllowedClasses(labels, road, gsd_m, options);
    tr.confident_road_px = cv::countNonZero(allowed == classify::ClassBit(classify::kRoad));
    tr.not_road_px = cv::countNonZero(allowed == classify::kNotRoad);
    if (valid == 0 || static_cast<double>(tr.confident_road_px) <
                          options.min_road_fraction * static_cast<double>(valid)) {
      rep.rounds.push_back(tr);
      rep.warning = TooLittleRoad(round, tr.confident_road_px, valid, options.min_road_fraction);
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
  json->Key("self_trained").Bool(self_trained).Key("kept_round").Int(kept_round);
  json->Key("collapsed_rounds").Int(collapsed_rounds);
  json->Key("last_road_shape_share").Double(last_road_shape_share, 4);
  json->Key("rounds").BeginArray();
  for (const TeachRound& r : rounds) {
    json->BeginObject();
    json->Key("road_fraction_before").Double(r.road_fraction_before, 4);
    json->Key("confident_road_px").Int(r.confident_road_px);
    json->Key("not_road_px").Int(r.not_road_px);
    json->Key("components").Int(r.components);
    json->Key("seed_class").String(classify::ClassName(r.seed_class));
    json->Key("road_shape_share").Double(r.road_shape_share, 4);
    json->Key("adaptation");
    r.adaptation.WriteJson(json);
    json->EndObject();
  }
  json->EndArray();
  json->EndObject();
}

std::string TeachReport::Summary() const {
  std::string s = applied ? (self_trained ? "self-trained by structure:" : "taught by structure:")
                          : "not taught:";
  for (size_t i = 0; i < rounds.size(); ++i) {
    const TeachRound& r = rounds[i];
    char buf[240];
    if (self_trained) {
      std::snprintf(buf,
                    sizeof(buf),
                    " round %zu road %.1f%% of the pixels (%.1f%% of it road-shaped), seed %s: %d "
                    "components (%lld px), %lld px far from them;",
                    i + 1,
                    100.0 * r.road_fraction_before,
                    100.0 * r.road_shape_share,
                    classify::ClassName(r.seed_class),
                    r.components,
                    static_cast<long long>(r.confident_road_px),
                    static_cast<long long>(r.not_road_px));
      s += buf;
      continue;
    }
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
  if (self_trained) {
    char buf[120];
    std::snprintf(buf,
                  sizeof(buf),
                  "; last model's road %.1f%% road-shaped; kept the model of round %d%s",
                  100.0 * last_road_shape_share,
                  kept_round,
                  collapsed_rounds > 0 ? " (some rounds collapsed a class)" : "");
    s += buf;
  }
  if (!warning.empty()) s += " (" + warning + ")";
  return s;
}

}  // namespace survey::features

#include "survey/ingest/lineage.h"

#include <GeographicLib/LocalCartesian.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "survey/ingest/branch_match.h"
#include "survey/ingest/misregistration.h"
#include "survey/ingest/point_grid.h"
#include "survey/util/error.h"

namespace survey::ingest {
namespace {

struct Point {
  cv::Point2d en;  // metres in the tangent plane
  const store::IntersectionRecord* record = nullptr;
};

// Records the result and applies `updates` in one store transaction.
void RecordAlignment(store::Store& store,
                     store::SurveyId survey,
                     const LineageResult& r,
                     const std::vector<store::LineageUpdate>& updates = {}) {
  store::AlignmentRecord a;
  a.survey_id = survey;
  a.offset_east_m = r.offset_east_m;
  a.offset_north_m = r.offset_north_m;
  a.pairs = r.pairs;
  a.matched = r.matched;
  a.reference_intersections = r.reference_intersections;
  store.RecordAlignment(a, updates);
}

}  // namespace

void LineageOptions::Check() const {
  if (!(search_radius_m > 0 && inlier_m > 0 && match_radius_m > 0))
    throw OptionError("lineage radii must be > 0");
  if (iterations < 1 || min_pairs < 1) throw OptionError("lineage iterations, min_pairs >= 1");
  if (!(max_azimuth_diff_deg > 0 && max_azimuth_diff_deg <= 180))
    throw OptionError("lineage max_azimuth_diff_deg must be in (0, 180]");
  if (!(partial_radius_m >= 0 && partial_radius_m <= match_radius_m))
    throw OptionError("lineage partial_radius_m must be in [0, match_radius_m]");
}

LineageResult MatchLineages(store::Store& store,
                            store::SurveyId survey,
                            const LineageOptions& options) {
  options.Check();
  LineageResult result;
  const std::vector<store::IntersectionRecord> fresh = store.Intersections(survey);
  result.survey_intersections = static_cast<int>(fresh.size());
  if (fresh.empty()) {
    RecordAlignment(store, survey, result);
    return result;
  }
  store::LonLatBox box{fresh[0].position.lon_deg,
                       fresh[0].position.lat_deg,
                       fresh[0].position.lon_deg,
                       fresh[0].position.lat_deg};
  for (const auto& r : fresh) {
    box.lon_min_deg = std::min(box.lon_min_deg, r.position.lon_deg);
    box.lon_max_deg = std::max(box.lon_max_deg, r.position.lon_deg);
    box.lat_min_deg = std::min(box.lat_min_deg, r.position.lat_deg);
    box.lat_max_deg = std::max(box.lat_max_deg, r.position.lat_deg);
  }
  const double centre_lat = 0.5 * (box.lat_min_deg + box.lat_max_deg);
  const double centre_lon = 0.5 * (box.lon_min_deg + box.lon_max_deg);
  // Grow by the search radius (plus slack) so edge intersections find theirs.
  const double margin_deg = (options.search_radius_m + options.match_radius_m) * 2.0 / 111000.0;
  const double margin_lon = margin_deg / std::max(0.01, std::cos(centre_lat * CV_PI / 180.0));
  box.lon_min_deg = std::max(-180.0, box.lon_min_deg - margin_lon);
  box.lon_max_deg = std::min(180.0, box.lon_max_deg + margin_lon);
  box.lat_min_deg = std::max(-90.0, box.lat_min_deg - margin_deg);
  box.lat_max_deg = std::min(90.0, box.lat_max_deg + margin_deg);

  // Lineage heads: the latest earlier member of each lineage.
  std::map<store::LineageId, store::IntersectionRecord> heads;
  for (store::IntersectionRecord& r : store.QueryBox(box)) {
    if (r.survey_id >= survey) continue;
    auto it = heads.find(r.lineage_id);
    if (it == heads.end() || r.survey_id > it->second.survey_id) heads[r.lineage_id] = std::move(r);
  }
  result.reference_intersections = static_cast<int>(heads.size());
  if (heads.empty()) {
    RecordAlignment(store, survey, result);
    return result;
  }
  const GeographicLib::LocalCartesian plane(centre_lat, centre_lon, 0.0);
  auto en_of = [&](const store::IntersectionRecord& r) {
    double e = 0, n = 0, u = 0;
    plane.Forward(r.position.lat_deg, r.position.lon_deg, 0.0, e, n, u);
    return cv::Point2d(e, n);
  };
  std::vector<Point> refs, news;
  for (const auto& [lineage, r] : heads) refs.push_back({en_of(r), &r});
  for (const auto& r : fresh) news.push_back({en_of(r), &r});
  std::vector<cv::Point2d> ref_points;
  for (const Point& r : refs) ref_points.push_back(r.en);
  const PointGrid grid(ref_points, 25.0);

  // 1. The global offset (translation only: misregistration.h).
  std::vector<AlignmentPoint> fresh_points, reference_points;
  for (const Point& p : news) fresh_points.push_back({p.en, p.record->n_branches()});
  for (const Point& r : refs) reference_points.push_back({r.en, r.record->n_branches()});
  MisregistrationOptions mo;
  mo.search_radius_m = options.search_radius_m;
  mo.inlier_m = options.inlier_m;
  mo.iterations = options.iterations;
  mo.min_pairs = options.min_pairs;
  const Misregistration misregistration =
      EstimateMisregistration(fresh_points, reference_points, mo);
  const cv::Point2d t = misregistration.offset_m;
  result.pairs = misregistration.pairs;
  result.offset_east_m = t.x;
  result.offset_north_m = t.y;

  // 2. One-to-one matches, closest first.
  // (branch counts differ, distance, new, reference): equal counts first.
  std::vector<std::tuple<int, double, int, int>> pairs;
  for (int k = 0; k < static_cast<int>(news.size()); ++k) {
    const Point& p = news[k];
    for (int i : grid.Near(p.en + t, options.match_radius_m)) {
      const auto& ref = *refs[i].record;
      const auto& a = ref.branch_azimuths_deg;
      const auto& b = p.record->branch_azimuths_deg;
      const double dist = cv::norm(refs[i].en - (p.en + t));
      const size_t fewer = std::min(a.size(), b.size());
      // Tiers, taken in order: 0 equal counts, 1 branch subset, 2 all but
      // one branch in common, close by.
      int tier = -1;
      if (a.size() == b.size() && BranchMismatchDeg(a, b) <= options.max_azimuth_diff_deg) {
        tier = 0;
      } else if (options.allow_branch_subset && fewer >= 3 &&
                 BranchSubsetMismatchDeg(a, b) <= options.max_azimuth_diff_deg) {
        tier = 1;
      } else if (options.partial_radius_m > 0 && dist <= options.partial_radius_m && fewer >= 3 &&
                 CommonBranchesMismatchDeg(a, b, fewer - 1) <= options.max_azimuth_diff_deg) {
        tier = 2;
      }
      if (tier < 0) continue;
      pairs.emplace_back(tier, dist, k, i);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> new_used(news.size()), ref_used(refs.size());
  std::vector<store::LineageUpdate> updates;
  for (const auto& [tier, dist, k, i] : pairs) {
    if (new_used[k] || ref_used[i]) continue;
    new_used[k] = ref_used[i] = true;
    updates.push_back(
        {news[k].record->id, refs[i].record->lineage_id, refs[i].record->persistence + 1});
  }
  std::sort(updates.begin(), updates.end(), [](const auto& a, const auto& b) {
    return a.feature_id < b.feature_id;
  });
  result.matched = static_cast<int>(updates.size());
  RecordAlignment(store, survey, result, updates);
  return result;
}

}  // namespace survey::ingest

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

// The lon/lat extent of `records` (not empty).
store::LonLatBox Extent(const std::vector<store::IntersectionRecord>& records) {
  store::LonLatBox box{records[0].position.lon_deg,
                       records[0].position.lat_deg,
                       records[0].position.lon_deg,
                       records[0].position.lat_deg};
  for (const auto& r : records) {
    box.lon_min_deg = std::min(box.lon_min_deg, r.position.lon_deg);
    box.lon_max_deg = std::max(box.lon_max_deg, r.position.lon_deg);
    box.lat_min_deg = std::min(box.lat_min_deg, r.position.lat_deg);
    box.lat_max_deg = std::max(box.lat_max_deg, r.position.lat_deg);
  }
  return box;
}

// The tier of a candidate pair at `dist` metres (after the offset), -1 if
// none; tiers are taken in order: 0 equal counts, 1 branch subset, 2 all
// but one branch in common, close by.
int MatchTier(const std::vector<double>& a,
              const std::vector<double>& b,
              double dist,
              const LineageOptions& options) {
  const size_t fewer = std::min(a.size(), b.size());
  if (a.size() == b.size() && BranchMismatchDeg(a, b) <= options.max_azimuth_diff_deg) return 0;
  if (options.allow_branch_subset && fewer >= 3 &&
      BranchSubsetMismatchDeg(a, b) <= options.max_azimuth_diff_deg) {
    return 1;
  }
  if (options.partial_radius_m > 0 && dist <= options.partial_radius_m && fewer >= 3 &&
      CommonBranchesMismatchDeg(a, b, fewer - 1) <= options.max_azimuth_diff_deg) {
    return 2;
  }
  return -1;
}

}  // namespace

void LineageOptions::Check() const {
  auto positive = [](const char* name, double v) {
    if (!(v > 0)) throw OptionError(StrCat("lineage ", name, " must be > 0, got ", v));
  };
  positive("search_radius_m", search_radius_m);
  positive("inlier_m", inlier_m);
  positive("match_radius_m", match_radius_m);
  if (iterations < 1)
    throw OptionError(StrCat("lineage iterations must be >= 1, got ", iterations));
  if (min_pairs < 1) throw OptionError(StrCat("lineage min_pairs must be >= 1, got ", min_pairs));
  if (!(max_azimuth_diff_deg > 0 && max_azimuth_diff_deg <= 180)) {
    throw OptionError(
        StrCat("lineage max_azimuth_diff_deg must be in (0, 180], got ", max_azimuth_diff_deg));
  }
  if (!(partial_radius_m >= 0 && partial_radius_m <= match_radius_m)) {
    throw OptionError(StrCat("lineage partial_radius_m must be in [0, match_radius_m = ",
                             match_radius_m,
                             "], got ",
                             partial_radius_m));
  }
}

store::LonLatBox LineageSearchBox(const std::vector<store::IntersectionRecord>& fresh,
                                  const LineageOptions& options) {
  SURVEY_CHECK(!fresh.empty());
  store::LonLatBox box = Extent(fresh);
  const double centre_lat = 0.5 * (box.lat_min_deg + box.lat_max_deg);
  // Grow by the search radius (plus slack) so edge intersections find theirs.
  const double margin_deg = (options.search_radius_m + options.match_radius_m) * 2.0 / 111000.0;
  const double margin_lon = margin_deg / std::max(0.01, std::cos(centre_lat * CV_PI / 180.0));
  box.lon_min_deg = std::max(-180.0, box.lon_min_deg - margin_lon);
  box.lon_max_deg = std::min(180.0, box.lon_max_deg + margin_lon);
  box.lat_min_deg = std::max(-90.0, box.lat_min_deg - margin_deg);
  box.lat_max_deg = std::min(90.0, box.lat_max_deg + margin_deg);
  return box;
}

std::vector<store::IntersectionRecord> LineageHeads(
    std::vector<store::IntersectionRecord> candidates, store::SurveyId survey) {
  std::map<store::LineageId, store::IntersectionRecord> heads;
  for (store::IntersectionRecord& r : candidates) {
    if (r.survey_id >= survey) continue;
    auto it = heads.find(r.lineage_id);
    if (it == heads.end() || r.survey_id > it->second.survey_id) heads[r.lineage_id] = std::move(r);
  }
  std::vector<store::IntersectionRecord> out;
  out.reserve(heads.size());
  for (auto& [lineage, r] : heads) out.push_back(std::move(r));
  return out;
}

LineageMatch MatchIntersections(const std::vector<store::IntersectionRecord>& fresh,
                                const std::vector<store::IntersectionRecord>& references,
                                const LineageOptions& options) {
  options.Check();
  LineageMatch match;
  LineageResult& result = match.result;
  result.survey_intersections = static_cast<int>(fresh.size());
  result.reference_intersections = static_cast<int>(references.size());
  if (fresh.empty() || references.empty()) return match;
  const store::LonLatBox extent = Extent(fresh);
  const double centre_lat = 0.5 * (extent.lat_min_deg + extent.lat_max_deg);
  const double centre_lon = 0.5 * (extent.lon_min_deg + extent.lon_max_deg);
  const GeographicLib::LocalCartesian plane(centre_lat, centre_lon, 0.0);
  auto en_of = [&](const store::IntersectionRecord& r) {
    double e = 0, n = 0, u = 0;
    plane.Forward(r.position.lat_deg, r.position.lon_deg, 0.0, e, n, u);
    return cv::Point2d(e, n);
  };
  // References by lineage id, so that ties are broken the same whatever
  // order they came in.
  std::vector<const store::IntersectionRecord*> by_lineage;
  for (const auto& r : references) by_lineage.push_back(&r);
  std::stable_sort(by_lineage.begin(), by_lineage.end(), [](const auto* a, const auto* b) {
    return a->lineage_id < b->lineage_id;
  });
  std::vector<Point> refs, news;
  for (const store::IntersectionRecord* r : by_lineage) refs.push_back({en_of(*r), r});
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
  // (tier, distance, new, reference): lower tiers first.
  std::vector<std::tuple<int, double, int, int>> pairs;
  for (int k = 0; k < static_cast<int>(news.size()); ++k) {
    const Point& p = news[k];
    for (int i : grid.Near(p.en + t, options.match_radius_m)) {
      const double dist = cv::norm(refs[i].en - (p.en + t));
      const int tier = MatchTier(
          refs[i].record->branch_azimuths_deg, p.record->branch_azimuths_deg, dist, options);
      if (tier < 0) continue;
      pairs.emplace_back(tier, dist, k, i);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> new_used(news.size()), ref_used(refs.size());
  std::vector<store::LineageUpdate>& updates = match.updates;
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
  return match;
}

LineageResult MatchLineages(store::Store& store,
                            store::SurveyId survey,
                            const LineageOptions& options) {
  options.Check();
  const std::vector<store::IntersectionRecord> fresh = store.Intersections(survey);
  std::vector<store::IntersectionRecord> heads;
  if (!fresh.empty())
    heads = LineageHeads(store.QueryBox(LineageSearchBox(fresh, options)), survey);
  const LineageMatch match = MatchIntersections(fresh, heads, options);
  RecordAlignment(store, survey, match.result, match.updates);
  return match.result;
}

}  // namespace survey::ingest

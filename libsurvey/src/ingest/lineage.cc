#include "survey/ingest/lineage.h"

#include <GeographicLib/LocalCartesian.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "survey/util/error.h"

namespace survey::ingest {
namespace {

struct Point {
  cv::Point2d en;  // metres in the tangent plane
  const store::IntersectionRecord* record = nullptr;
};

// References bucketed on a square grid, for radius searches.
class Grid {
 public:
  Grid(const std::vector<Point>& points, double cell_m) : points_(points), cell_m_(cell_m) {
    for (int i = 0; i < static_cast<int>(points.size()); ++i)
      cells_[Key(points[i].en)].push_back(i);
  }
  // Indices within radius_m of p, in index order.
  std::vector<int> Near(const cv::Point2d& p, double radius_m) const {
    std::vector<int> out;
    const auto [cx, cy] = Key(p);
    const int reach = static_cast<int>(std::ceil(radius_m / cell_m_));
    for (int dx = -reach; dx <= reach; ++dx) {
      for (int dy = -reach; dy <= reach; ++dy) {
        auto it = cells_.find({cx + dx, cy + dy});
        if (it == cells_.end()) continue;
        for (int i : it->second) {
          if (cv::norm(points_[i].en - p) <= radius_m) out.push_back(i);
        }
      }
    }
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  std::pair<int64_t, int64_t> Key(const cv::Point2d& p) const {
    return {static_cast<int64_t>(std::floor(p.x / cell_m_)),
            static_cast<int64_t>(std::floor(p.y / cell_m_))};
  }
  const std::vector<Point>& points_;
  double cell_m_;
  std::map<std::pair<int64_t, int64_t>, std::vector<int>> cells_;
};

double AngleDiffDeg(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

// Largest branch azimuth difference under the best cyclic alignment.
double BranchMismatchDeg(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = a.size();
  double best = 360.0;
  for (size_t shift = 0; shift < n; ++shift) {
    double worst = 0.0;
    for (size_t i = 0; i < n; ++i) worst = std::max(worst, AngleDiffDeg(a[i], b[(i + shift) % n]));
    best = std::min(best, worst);
  }
  return best;
}

// Calls fn(subset) for every k-element subset of v (at most 32 long), order
// kept, in one reused buffer.
template <typename Fn>
void ForEachSubset(const std::vector<double>& v, size_t k, std::vector<double>* subset, Fn fn) {
  for (uint32_t mask = 0; mask < (1u << v.size()); ++mask) {
    if (static_cast<size_t>(__builtin_popcount(mask)) != k) continue;
    subset->clear();
    for (size_t i = 0; i < v.size(); ++i) {
      if (mask & (1u << i)) subset->push_back(v[i]);
    }
    fn(*subset);
  }
}

// As above when one list is shorter: its branches are matched to an
// order-preserving subset of the other's (the azimuths are sorted, so a
// subset under a cyclic shift), the best such subset taken.
double BranchSubsetMismatchDeg(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() == b.size()) return BranchMismatchDeg(a, b);
  const std::vector<double>& small = a.size() < b.size() ? a : b;
  const std::vector<double>& large = a.size() < b.size() ? b : a;
  if (small.empty() || large.size() > 16) return 360.0;
  double best = 360.0;
  std::vector<double> subset;
  ForEachSubset(large, small.size(), &subset, [&](const std::vector<double>& s) {
    best = std::min(best, BranchMismatchDeg(small, s));
  });
  return best;
}

// The best order-preserving matching of `k` branches of `a` to `k` of `b`
// (k <= both sizes): the largest azimuth difference of the best choice.
// Lists longer than 8 are not searched (360 returned).
double CommonBranchesMismatchDeg(const std::vector<double>& a,
                                 const std::vector<double>& b,
                                 size_t k) {
  if (k == 0 || k > a.size() || k > b.size() || a.size() > 8 || b.size() > 8) return 360.0;
  double best = 360.0;
  std::vector<double> from_a, from_b;
  ForEachSubset(a, k, &from_a, [&](const std::vector<double>& x) {
    ForEachSubset(b, k, &from_b, [&](const std::vector<double>& y) {
      best = std::min(best, BranchMismatchDeg(x, y));
    });
  });
  return best;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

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
  const Grid grid(refs, 25.0);

  // 1. The global offset.
  cv::Point2d t(0, 0);
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    std::vector<cv::Point2d> d;
    for (const Point& p : news) {
      double best = 1e300;
      cv::Point2d best_d;
      for (int i : grid.Near(p.en + t, options.search_radius_m)) {
        if (refs[i].record->n_branches() != p.record->n_branches()) continue;
        const double dist = cv::norm(refs[i].en - (p.en + t));
        if (dist < best) best = dist, best_d = refs[i].en - p.en;
      }
      if (best < 1e300) d.push_back(best_d);
    }
    if (static_cast<int>(d.size()) < options.min_pairs) {
      t = {0, 0};
      result.pairs = 0;
      break;
    }
    std::vector<double> dx, dy;
    for (const auto& v : d) dx.push_back(v.x), dy.push_back(v.y);
    const cv::Point2d median(Median(dx), Median(dy));
    cv::Point2d sum(0, 0);
    int inliers = 0;
    for (const auto& v : d) {
      if (cv::norm(v - median) <= options.inlier_m) sum += v, ++inliers;
    }
    t = inliers > 0 ? sum / inliers : median;
    result.pairs = inliers;
  }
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
      } else if (options.partial_radius_m > 0 && dist <= options.partial_radius_m &&
                 fewer >= 3 &&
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

#include "survey/diff/diff.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <tuple>

#include "survey/diff/raster_registration.h"
#include "survey/eval/geometry.h"
#include "survey/ingest/branch_match.h"
#include "survey/ingest/point_grid.h"
#include "survey/ingest/tile_coverage.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"

namespace survey::diff {
namespace {

using eval::Vec2;

cv::Point2d Cv(const Vec2& v) { return {v.x(), v.y()}; }
Vec2 Eig(const cv::Point2d& p) { return {p.x, p.y}; }

// Unit vector of an azimuth (clockwise from north).
Vec2 Direction(double azimuth_deg) {
  const double a = azimuth_deg * CV_PI / 180.0;
  return {std::sin(a), std::cos(a)};
}

struct Box {
  double min_x = 1e300, min_y = 1e300, max_x = -1e300, max_y = -1e300;
  void Extend(const Vec2& p) {
    min_x = std::min(min_x, p.x()), max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y()), max_y = std::max(max_y, p.y());
  }
  bool empty() const { return min_x > max_x; }
  bool Contains(const Vec2& p, double margin = 0.0) const {
    return p.x() >= min_x - margin && p.x() <= max_x + margin && p.y() >= min_y - margin &&
           p.y() <= max_y + margin;
  }
  bool Overlaps(const Box& o, double margin) const {
    return !empty() && !o.empty() && min_x <= o.max_x + margin && o.min_x <= max_x + margin &&
           min_y <= o.max_y + margin && o.min_y <= max_y + margin;
  }
};

// What one survey saw at a point of its own frame.
struct Seen {
  bool covered = false;
  int road_pct = -1;  // -1: unknown (no coverage stored)
};

class CoverageLookup {
 public:
  CoverageLookup(const SurveyData& s,
                 const eval::LocalFrame& frame,
                 const Box& feature_box,
                 double min_usable_pct)
      : data_(s), frame_(frame), feature_box_(feature_box), min_usable_pct_(min_usable_pct) {}

  bool assumed() const { return data_.coverage.empty(); }

  // What the survey saw at a point of its own frame: covered only when the
  // cell and its eight neighbours (kCoverageCellM apart, across tiles) are
  // usable, so a feature at the footprint's edge, half in view, counts as
  // unseen; road pixels from the cell itself.
  Seen At(const Vec2& own) const {
    Seen seen;
    // No coverage stored: unknown, so never "seen without the feature".
    if (assumed()) return seen;
    seen = Cell(own);
    const double step = ingest::kCoverageCellM;
    for (int dx = -1; dx <= 1 && seen.covered; ++dx) {
      for (int dy = -1; dy <= 1 && seen.covered; ++dy) {
        if (dx || dy) seen.covered = Cell(own + Vec2(dx * step, dy * step)).covered;
      }
    }
    return seen;
  }

 private:
  Seen Cell(const Vec2& own) const {
    Seen seen;
    double lon = 0, lat = 0;
    frame_.LonLatFromEnu(own, &lon, &lat);
    const store::LonLat p{lon, lat};
    for (const store::TileCoverage& t : data_.coverage) {
      if (!t.box.Contains(p)) continue;
      int c = 0, r = 0;
      if (!t.CellOf(p, &c, &r)) continue;
      const size_t k = static_cast<size_t>(r) * t.cols + c;
      if (t.usable_pct[k] < min_usable_pct_) continue;
      seen.covered = true;
      seen.road_pct = std::max(seen.road_pct, static_cast<int>(t.road_pct[k]));
    }
    return seen;
  }

  const SurveyData& data_;
  const eval::LocalFrame& frame_;
  Box feature_box_;
  double min_usable_pct_;
};

// What a survey saw along a branch: samples kBranchSamplesM out from the
// intersection (beyond the crossing road's half width and the 8 m coverage
// cells that still hold it); `road` when three of the four show road pixels
// (a road-like roof built over a removed street holds two).
constexpr double kBranchSamplesM[] = {12.0, 18.0, 24.0, 30.0};
struct BranchView {
  bool covered = false;  // a sample seen
  bool road = false;
  int seen = 0;  // samples seen
  // Clearly without the road: three samples seen and not road (samples the
  // survey did not see are no evidence either way).
  bool absent() const { return seen >= 3 && !road; }
};
template <typename SeenFn>
BranchView LookAlong(const Vec2& p,
                     double azimuth_deg,
                     SeenFn seen,
                     double road_evidence_pct,
                     int min_road_samples = 3) {
  BranchView v;
  int road = 0;
  for (double d : kBranchSamplesM) {
    const Seen s = seen(Vec2(p + Direction(azimuth_deg) * d));
    v.seen += s.covered;
    road += s.covered && s.road_pct >= road_evidence_pct;
  }
  v.covered = v.seen > 0;
  // Road: min_road_samples of the four, or every sample seen when at least
  // two were (a branch half in an unseen patch is not gone for that).
  v.road = road >= min_road_samples || (road == v.seen && road >= 2);
  return v;
}

// The road arms a survey's pixels show around a point: every 10 deg a
// direction is road when the coverage cells at 15 and 22 m both show road
// pixels; arms are the runs of road directions around the circle (a 7 m
// street at 15-22 m spans one to three directions; branches of a junction
// are further apart). Directions the survey did not see count as not road.
template <typename SeenFn>
int RoadArms(const Vec2& p, SeenFn seen, double road_evidence_pct) {
  constexpr int kDirections = 36;
  bool road[kDirections];
  for (int k = 0; k < kDirections; ++k) {
    road[k] = true;
    for (double d : {15.0, 22.0}) {
      const Seen s = seen(Vec2(p + Direction(k * 10.0) * d));
      road[k] = road[k] && s.covered && s.road_pct >= road_evidence_pct;
    }
  }
  int arms = 0, on = 0;
  for (int k = 0; k < kDirections; ++k) {
    on += road[k];
    arms += road[k] && !road[(k + kDirections - 1) % kDirections];
  }
  return on == kDirections ? 1 : arms;  // all road: a square, a parking lot
}

// A branch clearly gone in a survey: at least three of its four samples
// seen, at most one of them with road pixels.
template <typename SeenFn>
bool BranchGone(const Vec2& p, double azimuth_deg, SeenFn seen, double road_evidence_pct) {
  int seen_samples = 0, road = 0;
  for (double d : kBranchSamplesM) {
    const Seen s = seen(Vec2(p + Direction(azimuth_deg) * d));
    seen_samples += s.covered;
    road += s.covered && s.road_pct >= road_evidence_pct;
  }
  return seen_samples >= 3 && road <= 1;
}

struct Sample {
  Vec2 p;
  Vec2 dir;  // unit
};

// Samples every step_m along a polyline (ends included), with the local
// direction.
std::vector<Sample> SamplePolyline(const eval::Polyline& line, double step_m) {
  std::vector<Sample> out;
  double carry = 0.0;
  for (size_t k = 0; k + 1 < line.size(); ++k) {
    const Vec2 a = line[k], b = line[k + 1];
    const double len = (b - a).norm();
    if (len <= 0) continue;
    const Vec2 dir = (b - a) / len;
    double s = carry;
    for (; s < len; s += step_m) out.push_back({a + dir * s, dir});
    carry = s - len;
  }
  if (line.size() >= 2) {
    const Vec2 a = line[line.size() - 2], b = line.back();
    const Vec2 d = (b - a).norm() > 0 ? Vec2((b - a).normalized()) : Vec2(1, 0);
    out.push_back({b, d});
  }
  return out;
}

struct RoadMatch {
  double total_m = 0.0;
  double matched_m = 0.0;
  double kept_unmatched_m = 0.0;           // in runs >= min_change_length_m
  double gone_m = 0.0;                     // of those: covered by the other survey, no road pixels
  double unobserved_m = 0.0;               // of those: not covered
  double evidence_m = 0.0;                 // of those: road pixels present
  std::set<int> partners;                  // polyline indices of the other network
  std::vector<eval::Polyline> gone_parts;  // runs of gone samples (frame)
};

// `line` against the other network `index` (both in the older survey's
// frame); `seen` tells what the other survey saw at a frame point.
template <typename SeenFn>
RoadMatch MatchRoad(const eval::Polyline& line,
                    const eval::SegmentIndex& index,
                    const DiffOptions& o,
                    SeenFn seen) {
  RoadMatch m;
  const std::vector<Sample> samples = SamplePolyline(line, o.sample_step_m);
  if (samples.empty()) return m;
  const double cos_tol = std::cos(o.road_direction_deg * CV_PI / 180.0);
  std::vector<bool> matched(samples.size(), false);
  for (size_t k = 0; k < samples.size(); ++k) {
    const Sample& s = samples[k];
    const eval::NearestSegment n = index.Nearest(s.p, o.road_buffer_m, [&](int pl, int seg) {
      const auto& q = index.polylines()[pl];
      const Vec2 d = q[seg + 1] - q[seg];
      const double len = d.norm();
      return len > 0 && std::abs(d.dot(s.dir)) / len >= cos_tol;
    });
    if (n.found) matched[k] = true, m.partners.insert(n.polyline);
  }
  const double step = samples.size() > 1 ? eval::PolylineLength(line) / (samples.size() - 1) : 0.0;
  m.total_m = step * (samples.size() - 1);
  for (size_t k = 0; k < samples.size();) {
    size_t e = k;
    while (e < samples.size() && matched[e] == matched[k]) ++e;
    const double run_m = step * (e - k);
    if (matched[k]) {
      m.matched_m += run_m;
    } else if (run_m >= o.min_change_length_m) {
      m.kept_unmatched_m += run_m;
      eval::Polyline part;
      for (size_t i = k; i < e; ++i) {
        const Seen v = seen(samples[i].p);
        const bool gone = v.covered && v.road_pct < o.road_evidence_pct;
        if (!v.covered) {
          m.unobserved_m += step;
        } else if (!gone) {
          m.evidence_m += step;
        } else {
          m.gone_m += step;
        }
        if (gone) part.push_back(samples[i].p);
        if ((!gone || i + 1 == e) && part.size() >= 2) m.gone_parts.push_back(part);
        if (!gone) part.clear();
      }
    }
    k = e;
  }
  m.matched_m = std::min(m.matched_m, m.total_m);
  return m;
}

std::vector<store::LonLat> Geometry(const store::IntersectionRecord& r) { return {r.position}; }

}  // namespace

void DiffOptions::Check() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0 && std::isfinite(v))) throw OptionError(StrCat("diff: ", name, " must be > 0"));
  };
  positive(search_radius_m, "search radius");
  positive(inlier_m, "inlier distance");
  if (min_intersection_pairs < 1) throw OptionError("diff: min_intersection_pairs must be >= 1");
  positive(intersection_radius_m, "--intersection-radius-m");
  positive(road_buffer_m, "--road-buffer-m");
  positive(sample_step_m, "sample step");
  if (!(min_change_length_m >= 0)) throw OptionError("diff: --min-change-m must be >= 0");
  if (!(max_azimuth_diff_deg > 0 && max_azimuth_diff_deg <= 180))
    throw OptionError("diff: --max-azimuth-diff-deg must be in (0, 180]");
  if (!(road_direction_deg > 0 && road_direction_deg < 90))
    throw OptionError("diff: road direction tolerance must be in (0, 90)");
  if (!(vanished_overlap >= 0 && vanished_overlap < unchanged_overlap && unchanged_overlap <= 1))
    throw OptionError("diff: overlap thresholds must satisfy 0 <= vanished < unchanged <= 1");
  if (!(min_usable_pct >= 0 && min_usable_pct <= 100 && road_evidence_pct >= 0 &&
        road_evidence_pct <= 100))
    throw OptionError("diff: coverage percentages must be in [0, 100]");
  if (estimate_scale && !estimate_rotation)
    throw OptionError("diff: --scale needs the rotation (drop --no-rotation)");
}

const char* KindName(Kind kind) {
  switch (kind) {
    case Kind::kUnchanged:
      return "unchanged";
    case Kind::kAdded:
      return "added";
    case Kind::kRemoved:
      return "removed";
    case Kind::kChanged:
      return "changed";
    case Kind::kNotObserved:
      return "not_observed";
  }
  return "?";
}

SurveyData LoadSurvey(const store::Store& store, const std::string& name) {
  const std::vector<store::SurveyRecord> surveys = store.Surveys();
  std::string names;
  for (const auto& s : surveys) names += (names.empty() ? "" : ", ") + s.name;
  SurveyData d;
  d.store_path = store.path();
  if (surveys.empty()) throw InputError(StrCat(store.path(), ": the store holds no survey"));
  if (name.empty()) {
    if (surveys.size() > 1) {
      throw OptionError(StrCat(store.path(),
                               " holds ",
                               surveys.size(),
                               " surveys (",
                               names,
                               "): name one with --from/--to"));
    }
    d.survey = surveys[0];
  } else {
    const auto found = store.FindSurvey(name);
    if (!found) {
      throw InputError(
          StrCat(store.path(), ": no survey named '", name, "' (the store holds: ", names, ")"));
    }
    d.survey = *found;
  }
  d.intersections = store.Intersections(d.survey.id);
  d.roads = store.Roads(d.survey.id);
  if (store.schema_version() >= 5) d.coverage = store.Coverage(d.survey.id);
  for (const store::TileLogEntry& e : store.TileLog(d.survey.id)) {
    (e.status == store::TileStatus::kDone ? d.tiles_done : d.tiles_failed) += 1;
  }
  return d;
}

DiffResult Diff(const SurveyData& from, const SurveyData& to, const DiffOptions& o) {
  o.Check();
  DiffResult result;
  result.from_label = from.store_path + ":" + from.survey.name;
  result.to_label = to.store_path + ":" + to.survey.name;
  result.from_intersections = static_cast<int>(from.intersections.size());
  result.to_intersections = static_cast<int>(to.intersections.size());
  result.from_roads = static_cast<int>(from.roads.size());
  result.to_roads = static_cast<int>(to.roads.size());

  // The frame: the centre of the older survey's features (else the newer's).
  double lon_min = 1e9, lon_max = -1e9, lat_min = 1e9, lat_max = -1e9;
  auto extend = [&](const store::LonLat& p) {
    lon_min = std::min(lon_min, p.lon_deg), lon_max = std::max(lon_max, p.lon_deg);
    lat_min = std::min(lat_min, p.lat_deg), lat_max = std::max(lat_max, p.lat_deg);
  };
  for (const SurveyData* s : {&from, &to}) {
    for (const auto& r : s->intersections) extend(r.position);
    for (const auto& r : s->roads)
      for (const auto& p : r.polyline) extend(p);
    if (lon_min <= lon_max) break;
  }
  if (lon_min > lon_max) {
    throw InputError(StrCat("neither ",
                            result.from_label,
                            " nor ",
                            result.to_label,
                            " holds any feature: nothing to compare"));
  }
  result.frame_origin = {0.5 * (lon_min + lon_max), 0.5 * (lat_min + lat_max)};
  const eval::LocalFrame frame(result.frame_origin.lon_deg, result.frame_origin.lat_deg);
  auto en = [&](const store::LonLat& p) { return frame.EnuFromLonLat(p.lon_deg, p.lat_deg); };

  // Features in the frame, each survey in its own registration.
  std::vector<Vec2> from_pts, to_own;
  Box from_box, to_box;
  for (const auto& r : from.intersections) from_pts.push_back(en(r.position));
  for (const auto& r : to.intersections) to_own.push_back(en(r.position));
  std::vector<eval::Polyline> from_lines, to_own_lines;
  for (const auto& r : from.roads) {
    eval::Polyline l;
    for (const auto& p : r.polyline) l.push_back(en(p));
    from_lines.push_back(std::move(l));
  }
  for (const auto& r : to.roads) {
    eval::Polyline l;
    for (const auto& p : r.polyline) l.push_back(en(p));
    to_own_lines.push_back(std::move(l));
  }
  for (const auto& p : from_pts) from_box.Extend(p);
  for (const auto& l : from_lines)
    for (const auto& p : l) from_box.Extend(p);
  for (const auto& p : to_own) to_box.Extend(p);
  for (const auto& l : to_own_lines)
    for (const auto& p : l) to_box.Extend(p);
  auto cover_box = [&](const SurveyData& s, Box* box) {
    for (const auto& t : s.coverage) {
      box->Extend(en({t.box.lon_min_deg, t.box.lat_min_deg}));
      box->Extend(en({t.box.lon_max_deg, t.box.lat_max_deg}));
    }
  };
  Box from_area = from_box, to_area = to_box;
  cover_box(from, &from_area);
  cover_box(to, &to_area);
  if (!from_area.empty() && !to_area.empty() && !from_area.Overlaps(to_area, 50.0)) {
    throw InputError(StrCat("the surveys do not overlap: ",
                            result.from_label,
                            " and ",
                            result.to_label,
                            " are ",
                            std::lround(std::max({from_area.min_x - to_area.max_x,
                                                  to_area.min_x - from_area.max_x,
                                                  from_area.min_y - to_area.max_y,
                                                  to_area.min_y - from_area.max_y})),
                            " m apart"));
  }

  // 1. Misregistration: A(to) ~ from.
  ingest::MisregistrationOptions mo;
  mo.search_radius_m = o.search_radius_m;
  mo.inlier_m = o.inlier_m;
  mo.estimate_rotation = o.estimate_rotation;
  mo.estimate_scale = o.estimate_scale;
  std::vector<ingest::AlignmentPoint> fresh, reference;
  for (size_t k = 0; k < to_own.size(); ++k)
    fresh.push_back({Cv(to_own[k]), to.intersections[k].n_branches()});
  for (size_t k = 0; k < from_pts.size(); ++k)
    reference.push_back({Cv(from_pts[k]), from.intersections[k].n_branches()});
  ingest::Misregistration a = ingest::EstimateMisregistration(fresh, reference, mo);
  if (a.pairs < o.min_intersection_pairs) {
    // Few intersections (winding streets, a small scene): the centrelines.
    std::vector<ingest::AlignmentLine> fresh_lines, reference_lines;
    for (const auto& l : to_own_lines) {
      fresh_lines.emplace_back();
      for (const Vec2& p : l) fresh_lines.back().push_back(Cv(p));
    }
    for (const auto& l : from_lines) {
      reference_lines.emplace_back();
      for (const Vec2& p : l) reference_lines.back().push_back(Cv(p));
    }
    const std::string few = StrCat(a.pairs, " intersection pairs");
    a = ingest::EstimateMisregistrationFromCentrelines(fresh_lines, reference_lines, mo);
    const std::string lines = a.note;
    a.note = a.pairs > 0 ? StrCat("from centrelines: only ", few)
                         : StrCat("none: only ", few, "; centrelines: ", lines);
    if (a.pairs == 0 && !o.from_image.empty() && !o.to_image.empty()) {
      // Nor the centrelines: the rasters, when given.
      a = EstimateMisregistrationFromRasters(o.from_image, o.to_image, frame, {});
      a.note = StrCat(a.pairs > 0 ? "from rasters: only " : "none: only ",
                      few,
                      "; centrelines: ",
                      lines,
                      "; ",
                      a.note);
    }
  }
  result.misregistration = a;
  auto align = [&](const Vec2& p) { return Eig(a.Apply(Cv(p))); };
  std::vector<Vec2> to_pts;
  for (const auto& p : to_own) to_pts.push_back(align(p));
  std::vector<eval::Polyline> to_lines = to_own_lines;
  for (auto& l : to_lines)
    for (auto& p : l) p = align(p);

  const CoverageLookup to_seen_own(to, frame, to_box, o.min_usable_pct);
  const CoverageLookup from_seen(from, frame, from_box, o.min_usable_pct);
  // What each survey saw at a point of the older survey's frame.
  auto seen_new = [&](const Vec2& q) { return to_seen_own.At(Eig(a.Invert(Cv(q)))); };
  auto seen_old = [&](const Vec2& q) { return from_seen.At(q); };
  if (to_seen_own.assumed() || from_seen.assumed()) {
    result.coverage_source =
        "unknown: a survey without tile_coverage (ingested before schema version 5, or a "
        "version-4 store read without migrating) counts as not observed everywhere: nothing is "
        "called removed or added against it, and the covered area is 0";
  } else {
    result.coverage_source = "tile_coverage";
  }

  // Frame points (the newer survey's through A) as stored lon/lat.
  auto LonLats = [&](const eval::Polyline& part, bool newer) {
    std::vector<store::LonLat> out;
    for (const Vec2& q : part) {
      const Vec2 own = newer ? Eig(a.Invert(Cv(q))) : q;
      double lon = 0, lat = 0;
      frame.LonLatFromEnu(own, &lon, &lat);
      out.push_back({lon, lat});
    }
    return out;
  };

  // Road matching first: the intersections' rules look at its result.
  const double cell_m = std::max(4.0 * o.road_buffer_m, 10.0);
  const eval::SegmentIndex from_index(from_lines, cell_m), to_index(to_lines, cell_m);
  std::vector<RoadMatch> from_match(from_lines.size()), to_match(to_lines.size());
  for (size_t i = 0; i < from_lines.size(); ++i)
    from_match[i] = MatchRoad(from_lines[i], to_index, o, seen_new);
  for (size_t k = 0; k < to_lines.size(); ++k)
    to_match[k] = MatchRoad(to_lines[k], from_index, o, seen_old);
  // The stretches of road each survey has and the other does not (of roads
  // the road rules call changed, removed or added: at least
  // min_change_length_m gone), as an index: a junction's branch is lost or
  // gained only along such a stretch of its own survey's roads.
  auto gone_index = [&](const std::vector<RoadMatch>& matches) {
    std::vector<eval::Polyline> parts;
    for (const RoadMatch& m : matches) {
      if (m.gone_m < o.min_change_length_m) continue;
      parts.insert(parts.end(), m.gone_parts.begin(), m.gone_parts.end());
    }
    return eval::SegmentIndex(parts, cell_m);
  };
  const eval::SegmentIndex from_gone = gone_index(from_match), to_gone = gone_index(to_match);
  // A branch at p along a changed stretch of `gone`: two of its samples
  // within road_buffer_m of it.
  auto on_gone_road = [&](const Vec2& p, double azimuth_deg, const eval::SegmentIndex& gone) {
    int near = 0;
    for (double d : kBranchSamplesM)
      near += gone.Nearest(Vec2(p + Direction(azimuth_deg) * d), o.road_buffer_m).found;
    return near >= 2;
  };

  // 2. Intersections.
  std::vector<std::vector<double>> to_az(to.intersections.size());
  for (size_t k = 0; k < to_az.size(); ++k) {
    for (double az : to.intersections[k].branch_azimuths_deg)
      to_az[k].push_back(a.ApplyAzimuthDeg(az));
    std::sort(to_az[k].begin(), to_az[k].end());
  }
  std::vector<cv::Point2d> from_cv;
  for (const auto& p : from_pts) from_cv.push_back(Cv(p));
  const ingest::PointGrid from_grid(from_cv, 25.0);
  // (tier, distance, to, from, mismatch)
  std::vector<std::tuple<int, double, int, int, double>> pairs;
  for (int k = 0; k < static_cast<int>(to_pts.size()); ++k) {
    const auto& b = to_az[k];
    for (int i : from_grid.Near(Cv(to_pts[k]), o.intersection_radius_m)) {
      const auto& f = from.intersections[i].branch_azimuths_deg;
      const double dist = (from_pts[i] - to_pts[k]).norm();
      const size_t fewer = std::min(f.size(), b.size());
      if (f.size() == b.size()) {
        const double mm = ingest::BranchMismatchDeg(f, b);
        if (mm <= o.max_azimuth_diff_deg) {
          pairs.emplace_back(0, dist, k, i, mm);
          continue;
        }
      }
      if (fewer < 2) continue;
      double mm = f.size() != b.size() ? ingest::BranchSubsetMismatchDeg(f, b) : 360.0;
      if (mm > o.max_azimuth_diff_deg && fewer - 1 >= 2)
        mm = ingest::CommonBranchesMismatchDeg(f, b, fewer - 1);
      if (f.size() == b.size() && fewer - 1 < 2) mm = 360.0;
      if (mm <= o.max_azimuth_diff_deg) pairs.emplace_back(1, dist, k, i, mm);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> to_used(to_pts.size()), from_used(from_pts.size());
  for (const auto& [tier, dist, k, i, mm] : pairs) {
    if (to_used[k] || from_used[i]) continue;
    to_used[k] = from_used[i] = true;
    const auto& fr = from.intersections[i];
    const auto& tr = to.intersections[k];
    Change c;
    c.from_id = fr.id;
    c.to_id = tr.id;
    c.geometry = Geometry(tr);
    c.distance_m = dist;
    c.from_branches = fr.n_branches();
    c.to_branches = tr.n_branches();
    if (tier == 0) {
      c.kind = Kind::kUnchanged;
      c.azimuth_diff_deg = mm;
    } else {
      c.kind = Kind::kChanged;
      c.azimuth_diff_deg = mm;
      c.change = c.to_branches > c.from_branches   ? "branch_added"
                 : c.to_branches < c.from_branches ? "branch_lost"
                                                   : "branch_angles";
      // Each branch without a counterpart is looked at in the other survey:
      // not seen there (not_observed), road pixels there (not extracted, so
      // no change), no road there but the road along it matched in the
      // other survey's network (the junction extracted differently, no
      // change), else a real change.
      int unseen = 0, confirmed = 0, roads_matched = 0;
      auto weigh = [&](const std::vector<double>& mine,
                       const std::vector<double>& other,
                       const Vec2& p,
                       auto seen,
                       const eval::SegmentIndex& own_gone) {
        for (double az : mine) {
          bool paired = false;
          for (double b : other)
            paired = paired || ingest::AngleDiffDeg(az, b) <= o.max_azimuth_diff_deg;
          if (paired) continue;
          const BranchView v = LookAlong(p, az, seen, o.road_evidence_pct);
          if (v.road) continue;
          if (!v.absent()) {
            ++unseen;
          } else if (on_gone_road(p, az, own_gone)) {
            ++confirmed;
          } else {
            ++roads_matched;
          }
        }
      };
      weigh(fr.branch_azimuths_deg, to_az[k], from_pts[i], seen_new, from_gone);
      weigh(to_az[k], fr.branch_azimuths_deg, to_pts[k], seen_old, to_gone);
      if (confirmed == 0) {
        c.kind = unseen > 0 ? Kind::kNotObserved : Kind::kUnchanged;
        c.reason = unseen > 0 && (to_seen_own.assumed() || from_seen.assumed())
                       ? "no tile coverage stored: the unpaired branches cannot be judged"
                   : unseen > 0 ? "a branch runs where the other survey has no usable pixels"
                   : roads_matched > 0
                       ? "the branches differ but no road is gone or new along the unpaired "
                         "ones: the junction extracted differently"
                       : "the branches differ but the other survey shows road pixels "
                         "along the unpaired branches: not extracted there";
      }
    }
    result.changes.push_back(std::move(c));
  }
  // A branch of an intersection at p with a sample the survey did not see.
  auto branch_off = [&](const Vec2& p, const std::vector<double>& az, auto seen) {
    for (double b : az) {
      for (double d : kBranchSamplesM) {
        if (!seen(Vec2(p + Direction(b) * d)).covered) return true;
      }
    }
    return false;
  };
  // Road pixels along every branch of an intersection at p that the survey
  // saw (a branch running off its pixels does not count against); with
  // min_road_samples 2, the lenient test of a survey's own intersections.
  auto branches_seen =
      [&](const Vec2& p, const std::vector<double>& az, auto seen, int min_road_samples = 3) {
        if (az.empty()) return false;
        for (double b : az) {
          const BranchView v = LookAlong(p, b, seen, o.road_evidence_pct, min_road_samples);
          if (v.covered && !v.road) return false;
        }
        return true;
      };
  // One side of the diff for an intersection without a counterpart: its own
  // survey (where it was extracted) and the other one, as words for the
  // reasons, whether each has coverage stored, and what the intersection is
  // when the other survey's pixels show it gone.
  struct Side {
    const char* own;    // "older" or "newer"
    const char* other;  // the other survey
    bool own_assumed, other_assumed;
    Kind gone;                           // removed (older feature) or added (newer)
    const char* branch;                  // the change when a branch is gone in the other survey
    const eval::SegmentIndex* own_gone;  // the own survey's roads the other lacks
  };
  // An intersection of one survey without a counterpart where the other
  // survey's pixels still show a junction (`arms` >= 3 road arms): not
  // extracted there. Changed when one of its branches is clearly gone in the
  // other survey (the kind of change from the arm count), else not observed.
  // Returns false when the evidence does not decide (a branch gone but no
  // fewer arms than branches): the caller's other rules then apply.
  auto judge_unextracted = [&](const std::vector<double>& az,
                               const Vec2& p,
                               auto seen,
                               int arms,
                               const Side& side,
                               Change* c) {
    int gone = 0;
    for (double b : az)
      gone += BranchGone(p, b, seen, o.road_evidence_pct) && on_gone_road(p, b, *side.own_gone);
    const int n = static_cast<int>(az.size());
    if (gone == 0) {
      c->kind = Kind::kNotObserved;
      c->reason = StrCat("the ",
                         side.other,
                         " survey's road pixels show a junction of ",
                         arms,
                         " arms here; not extracted there");
      return true;
    }
    if (arms >= n) return false;
    c->kind = Kind::kChanged;
    c->change = side.branch;
    c->reason = StrCat("not extracted in the ",
                       side.other,
                       " survey, whose road pixels show ",
                       arms,
                       " arms here with ",
                       gone,
                       " of the ",
                       n,
                       " branches gone");
    return true;
  };
  // The kind of an intersection at p (branch azimuths az, in the older
  // survey's frame) that has no counterpart in the other survey: not
  // observed where the other survey did not see it, or shows road pixels
  // along every branch, or where its own survey shows no road along a branch
  // (an artefact); changed or not observed where the other survey's pixels
  // still show a junction; not observed where a branch runs off the other
  // survey's pixels; else gone (removed or added).
  auto judge_unmatched = [&](const Vec2& p,
                             const std::vector<double>& az,
                             auto seen_other,
                             auto seen_own,
                             const Side& side,
                             Change* c) {
    if (!seen_other(p).covered) {
      c->kind = Kind::kNotObserved;
      c->reason = side.other_assumed
                      ? StrCat("no tile coverage stored for the ", side.other, " survey")
                      : StrCat("no usable pixels in the ", side.other, " survey");
    } else if (branches_seen(p, az, seen_other) && !branch_off(p, az, seen_other)) {
      c->kind = Kind::kNotObserved;
      c->reason = StrCat(
          "road pixels along every branch in the ", side.other, " survey; not extracted there");
    } else if (!side.own_assumed && !branches_seen(p, az, seen_own, 2)) {
      c->kind = Kind::kNotObserved;
      c->reason = StrCat("a branch without road pixels in the ",
                         side.own,
                         " survey itself: an extraction artefact");
    } else if (const int arms = RoadArms(p, seen_other, o.road_evidence_pct);
               arms >= 3 && judge_unextracted(az, p, seen_other, arms, side, c)) {
      // A junction is still there in the other survey's pixels, not
      // extracted: changed where it shows fewer arms, one of its
      // branches clearly gone, else not observed.
    } else if (branch_off(p, az, seen_other)) {
      c->kind = Kind::kNotObserved;
      c->reason = StrCat("a branch runs off the ", side.other, " survey's usable pixels");
    } else if (std::none_of(az.begin(), az.end(), [&](double b) {
                 return on_gone_road(p, b, *side.own_gone);
               })) {
      // No road of its own survey gone along any branch: the roads there
      // are the same in both networks; the junction was extracted
      // differently (displaced, a branch traced astray).
      c->kind = Kind::kNotObserved;
      c->reason = StrCat("no road along its branches is missing from the ",
                         side.other,
                         " survey's network: the junction extracted differently there");
    } else {
      c->kind = side.gone;
    }
  };
  const Side older_side{"older",
                        "newer",
                        from_seen.assumed(),
                        to_seen_own.assumed(),
                        Kind::kRemoved,
                        "branch_lost",
                        &from_gone};
  const Side newer_side{"newer",
                        "older",
                        to_seen_own.assumed(),
                        from_seen.assumed(),
                        Kind::kAdded,
                        "branch_added",
                        &to_gone};
  for (size_t i = 0; i < from_pts.size(); ++i) {
    if (from_used[i]) continue;
    const auto& fr = from.intersections[i];
    Change c;
    c.from_id = fr.id;
    c.geometry = Geometry(fr);
    c.from_branches = fr.n_branches();
    judge_unmatched(from_pts[i], fr.branch_azimuths_deg, seen_new, seen_old, older_side, &c);
    result.changes.push_back(std::move(c));
  }
  for (size_t k = 0; k < to_pts.size(); ++k) {
    if (to_used[k]) continue;
    const auto& tr = to.intersections[k];
    Change c;
    c.to_id = tr.id;
    c.geometry = Geometry(tr);
    c.to_branches = tr.n_branches();
    judge_unmatched(to_pts[k], to_az[k], seen_old, seen_new, newer_side, &c);
    result.changes.push_back(std::move(c));
  }

  // 3. Roads (matched above).
  auto share = [](const RoadMatch& m) { return m.total_m > 0 ? m.matched_m / m.total_m : 1.0; };
  for (const RoadMatch& m : from_match) result.from_road_overlap.push_back(share(m));
  for (const RoadMatch& m : to_match) result.to_road_overlap.push_back(share(m));
  // A road "changed" in shape: a real unmatched stretch, with a counterpart.
  auto real_change = [&](const RoadMatch& m) {
    return m.gone_m >= o.min_change_length_m && share(m) > o.vanished_overlap;
  };
  // One road's change; `older`: of the older survey (else the newer). Returns
  // false for a newer road that needs no record (its counterpart is
  // reported unchanged).
  auto road_change = [&](const RoadMatch& m,
                         const store::RoadRecord& r,
                         bool older,
                         const std::vector<store::RoadRecord>& others,
                         Change* c) {
    const char* other = older ? "newer" : "older";
    c->road = true;
    (older ? c->from_id : c->to_id) = r.id;
    c->geometry = r.polyline;
    c->length_m = m.total_m;
    c->overlap = share(m);
    c->unmatched_m = m.kept_unmatched_m;
    for (int p : m.partners) c->matched_ids.push_back(others[p].id);
    if (m.gone_m < o.min_change_length_m) {
      if (c->overlap <= o.vanished_overlap && m.kept_unmatched_m > 0) {
        c->kind = Kind::kNotObserved;
        const bool no_coverage = (older ? to_seen_own : from_seen).assumed();
        c->reason = no_coverage ? StrCat("no tile coverage stored for the ", other, " survey")
                    : m.unobserved_m >= m.evidence_m
                        ? StrCat("no usable pixels in the ", other, " survey")
                        : StrCat("road pixels in the ", other, " survey; not extracted there");
        return true;
      }
      c->kind = Kind::kUnchanged;
      if (m.kept_unmatched_m > 0)
        c->reason = StrCat("parts not observed in the ", other, " survey");
      return older;
    }
    if (c->overlap <= o.vanished_overlap) {
      c->kind = older ? Kind::kRemoved : Kind::kAdded;
      return true;
    }
    c->kind = Kind::kChanged;
    c->change = older ? "shortened" : "extended";
    for (const auto& part : m.gone_parts) c->changed_parts.push_back(LonLats(part, !older));
    return true;
  };
  std::vector<int> from_change(from_lines.size(), -1), to_change(to_lines.size(), -1);
  for (size_t i = 0; i < from_lines.size(); ++i) {
    Change c;
    road_change(from_match[i], from.roads[i], true, to.roads, &c);
    if (c.kind == Kind::kChanged) from_change[i] = static_cast<int>(result.changes.size());
    result.changes.push_back(std::move(c));
  }
  for (size_t k = 0; k < to_lines.size(); ++k) {
    Change c;
    if (!road_change(to_match[k], to.roads[k], false, from.roads, &c)) continue;
    if (c.kind == Kind::kChanged) to_change[k] = static_cast<int>(result.changes.size());
    result.changes.push_back(std::move(c));
  }
  // Re-routed: a shortened road and an extended counterpart.
  for (size_t k = 0; k < to_lines.size(); ++k) {
    if (to_change[k] < 0) continue;
    for (int p : to_match[k].partners) {
      if (from_change[p] < 0 || !real_change(from_match[p])) continue;
      result.changes[from_change[p]].change = "re-routed";
      result.changes[to_change[k]].change = "re-routed";
    }
  }

  for (const Change& c : result.changes) {
    const int kind = static_cast<int>(c.kind);
    if (c.road) {
      ++result.roads_by_kind[kind];
      result.road_length_m_by_kind[kind] += c.length_m;
    } else {
      ++result.intersections_by_kind[kind];
    }
  }

  // Covered area: the newer survey's usable cells where the older one saw too.
  double area_m2 = 0.0;
  if (!to.coverage.empty() && !from.coverage.empty()) {
    for (const store::TileCoverage& t : to.coverage) {
      for (int r = 0; r < t.rows; ++r) {
        for (int c = 0; c < t.cols; ++c) {
          if (t.usable_pct[static_cast<size_t>(r) * t.cols + c] < o.min_usable_pct) continue;
          const store::LonLat p{t.origin.lon_deg + c * t.col_dlon_deg + r * t.row_dlon_deg,
                                t.origin.lat_deg + c * t.col_dlat_deg + r * t.row_dlat_deg};
          if (!seen_old(align(en(p))).covered) continue;
          area_m2 += t.cell_m * t.cell_m;
        }
      }
    }
  }
  result.covered_km2 = area_m2 * 1e-6;
  return result;
}

namespace {

void WriteChangeProperties(const Change& c, JsonWriter* w) {
  w->Key("kind").String(KindName(c.kind));
  w->Key("feature").String(c.road ? "road" : "intersection");
  if (!c.change.empty()) w->Key("change").String(c.change);
  if (!c.reason.empty()) w->Key("reason").String(c.reason);
  w->Key("from_id");
  c.from_id ? w->Int(c.from_id) : w->Null();
  w->Key("to_id");
  c.to_id ? w->Int(c.to_id) : w->Null();
  if (c.road) {
    w->Key("matched_ids").BeginArray();
    for (int64_t id : c.matched_ids) w->Int(id);
    w->EndArray();
    w->Key("length_m").Double(c.length_m, 6);
    w->Key("overlap").Double(c.overlap, 4);
    w->Key("unmatched_m").Double(c.unmatched_m, 6);
    if (!c.changed_parts.empty()) {
      w->Key("changed_parts").BeginArray();
      for (const auto& part : c.changed_parts) {
        w->BeginArray();
        for (const auto& p : part)
          w->BeginArray().Double(p.lon_deg, 10).Double(p.lat_deg, 10).EndArray();
        w->EndArray();
      }
      w->EndArray();
    }
  } else {
    if (c.distance_m >= 0) w->Key("distance_m").Double(c.distance_m, 4);
    if (c.from_branches >= 0) w->Key("from_branches").Int(c.from_branches);
    if (c.to_branches >= 0) w->Key("to_branches").Int(c.to_branches);
    if (c.azimuth_diff_deg >= 0) w->Key("azimuth_diff_deg").Double(c.azimuth_diff_deg, 4);
  }
}

}  // namespace

std::string ChangesGeoJson(const DiffResult& r) {
  JsonWriter w(1);
  w.BeginObject().Key("type").String("FeatureCollection");
  w.Key("from").String(r.from_label).Key("to").String(r.to_label);
  w.Key("features").BeginArray();
  for (const Change& c : r.changes) {
    w.BeginObject().Key("type").String("Feature");
    w.Key("geometry").BeginObject();
    if (c.road) {
      w.Key("type").String("LineString").Key("coordinates").BeginArray();
      for (const auto& p : c.geometry)
        w.BeginArray().Double(p.lon_deg, 10).Double(p.lat_deg, 10).EndArray();
      w.EndArray();
    } else {
      w.Key("type").String("Point").Key("coordinates").BeginArray();
      w.Double(c.geometry[0].lon_deg, 10).Double(c.geometry[0].lat_deg, 10).EndArray();
    }
    w.EndObject();
    w.Key("properties").BeginObject();
    WriteChangeProperties(c, &w);
    w.EndObject().EndObject();
  }
  w.EndArray().EndObject();
  return w.str() + "\n";
}

std::string SummaryJson(const DiffResult& r) {
  JsonWriter w(2);
  const ingest::Misregistration& m = r.misregistration;
  w.BeginObject();
  w.Key("from").String(r.from_label).Key("to").String(r.to_label);
  w.Key("frame_origin").BeginArray().Double(r.frame_origin.lon_deg, 10);
  w.Double(r.frame_origin.lat_deg, 10).EndArray();
  w.Key("misregistration").BeginObject();
  w.Key("convention")
      .String(
          "older = centre + offset + scale * R(rotation) * (newer - centre), metres east/north; "
          "rotation counter-clockwise");
  w.Key("centre_m").BeginArray().Double(m.centre_m.x, 6).Double(m.centre_m.y, 6).EndArray();
  w.Key("offset_east_m").Double(m.offset_m.x, 5).Key("offset_north_m").Double(m.offset_m.y, 5);
  w.Key("offset_sigma_m").Double(m.offset_sigma_m, 4);
  w.Key("rotation_deg").Double(m.rotation_deg(), 5);
  w.Key("rotation_sigma_deg").Double(m.rotation_sigma_rad * 180.0 / CV_PI, 4);
  w.Key("scale").Double(m.scale, 8);
  w.Key("offset_covariance_m2")
      .BeginArray()
      .Double(m.offset_cov_m2[0], 5)
      .Double(m.offset_cov_m2[1], 5)
      .Double(m.offset_cov_m2[2], 5)
      .EndArray();
  w.Key("inliers").Int(m.pairs).Key("residual_rms_m").Double(m.rms_m, 4);
  w.Key("method").String(m.method.empty() ? "none" : m.method);
  if (!m.note.empty()) w.Key("note").String(m.note);
  w.EndObject();
  w.Key("from_intersections").Int(r.from_intersections);
  w.Key("to_intersections").Int(r.to_intersections);
  w.Key("from_roads").Int(r.from_roads).Key("to_roads").Int(r.to_roads);
  w.Key("intersections").BeginObject();
  for (int k = 0; k < kKinds; ++k)
    w.Key(KindName(static_cast<Kind>(k))).Int(r.intersections_by_kind[k]);
  w.EndObject();
  w.Key("roads").BeginObject();
  for (int k = 0; k < kKinds; ++k) w.Key(KindName(static_cast<Kind>(k))).Int(r.roads_by_kind[k]);
  w.EndObject();
  w.Key("road_length_m").BeginObject();
  for (int k = 0; k < kKinds; ++k)
    w.Key(KindName(static_cast<Kind>(k))).Double(r.road_length_m_by_kind[k], 6);
  w.EndObject();
  w.Key("covered_km2").Double(r.covered_km2, 5);
  w.Key("coverage_source").String(r.coverage_source);
  w.EndObject();
  return w.str() + "\n";
}

std::vector<store::ChangeRow> ChangeRows(const DiffResult& r) {
  std::vector<store::ChangeRow> rows;
  for (const Change& c : r.changes) {
    store::ChangeRow row;
    row.road = c.road;
    row.geometry = c.geometry;
    row.kind = KindName(c.kind);
    row.change = c.change;
    row.from_id = c.from_id;
    row.to_id = c.to_id;
    row.distance_m = c.distance_m;
    JsonWriter w;
    w.BeginObject();
    WriteChangeProperties(c, &w);
    w.EndObject();
    row.evidence_json = w.str();
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace survey::diff

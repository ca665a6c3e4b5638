#include "survey/nav/matcher.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>

#include "survey/util/angles.h"
#include "survey/util/error.h"

namespace survey::nav {
namespace {

constexpr size_t kMaxSplineSections = 8;  // tried per frame, by decreasing turning
// One intersection's heading from its branch azimuths, 1-sigma before the
// sqrt(n_b) (the town's errors were 1-1.3 deg).
constexpr double kMinBranchHeadingSigmaDeg = 2.0;
// Straight sections within 30 degrees of each other are parallel.
const double kParallelCos = std::cos(30.0 * kRadPerDeg);

using Clock = std::chrono::steady_clock;
double MsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

Eigen::Vector2d Perp(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }

// x -> R x + t in (north, east); a rotation by theta turns azimuths by +theta.
struct Rigid {
  Eigen::Matrix2d r = Eigen::Matrix2d::Identity();
  Eigen::Vector2d t = Eigen::Vector2d::Zero();
  Eigen::Vector2d operator()(const Eigen::Vector2d& x) const { return r * x + t; }
  double angle_deg() const { return std::atan2(r(1, 0), r(0, 0)) * kDegPerRad; }
};

Rigid RotationAbout(const Eigen::Vector2d& from, const Eigen::Vector2d& to, double angle_deg) {
  Rigid x;
  x.r = Eigen::Rotation2Dd(angle_deg * kRadPerDeg).toRotationMatrix();
  x.t = to - x.r * from;
  return x;
}

Rigid Umeyama(const std::vector<Eigen::Vector2d>& src, const std::vector<Eigen::Vector2d>& dst) {
  Eigen::MatrixXd a(2, src.size()), b(2, dst.size());
  for (size_t i = 0; i < src.size(); ++i) a.col(i) = src[i], b.col(i) = dst[i];
  const Eigen::MatrixXd m = Eigen::umeyama(a, b, false);
  Rigid x;
  x.r = m.topLeftCorner(2, 2);
  x.t = m.topRightCorner(2, 1);
  return x;
}

struct MapIntersection {
  Eigen::Vector2d ne;
  std::vector<double> azimuths_deg;  // from NED north, sorted
  int64_t id = 0;
  double gsd_m = 0.0;  // of its survey's imagery, 0 unknown
};

// chi2_n(0.99) for n = 1..8 degrees of freedom (n_b branches).
constexpr double kChi2_99[] = {6.635, 9.210, 11.345, 13.277, 15.086, 16.812, 18.475, 20.090};

struct MapRoad {
  std::vector<Eigen::Vector2d> points;
  Eigen::Vector2d lo, hi;  // bounding box
};

// Distance from p to the segment a-b, with the closest point and the unit
// normal of the segment.
double SegmentDistance(const Eigen::Vector2d& p,
                       const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b,
                       Eigen::Vector2d* closest,
                       Eigen::Vector2d* normal) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  *closest = a + u * ab;
  *normal = len2 > 0.0 ? Perp(ab).normalized() : Eigen::Vector2d::UnitX();
  return (p - *closest).norm();
}

// Mean absolute branch azimuth difference at the best cyclic alignment
// (eq. 5 over n_b), with the mean signed difference map - frame there.
bool AzimuthAgreement(const std::vector<double>& frame,
                      const std::vector<double>& map,
                      double* mean_abs_deg,
                      double* mean_signed_deg,
                      double* spread_deg) {
  const size_t n = frame.size();
  if (n == 0 || map.size() != n) return false;
  double best = 1e300;
  for (size_t s = 0; s < n; ++s) {
    double sum_abs = 0.0, sum = 0.0, sum2 = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const double d = SignedAngleDifferenceDeg(map[(i + s) % n], frame[i]);
      sum_abs += std::abs(d);
      sum += d;
      sum2 += d * d;
    }
    if (sum_abs < best) {
      best = sum_abs;
      *mean_abs_deg = sum_abs / n;
      *mean_signed_deg = sum / n;
      *spread_deg = std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n)));
    }
  }
  return true;
}

// Signed interior angles (degrees) and sides of a polygon.
void PolygonShape(const std::vector<Eigen::Vector2d>& p,
                  std::vector<double>* angles_deg,
                  std::vector<double>* sides_m) {
  const size_t n = p.size();
  angles_deg->assign(n, 0.0);
  sides_m->assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& prev = p[(i + n - 1) % n];
    const Eigen::Vector2d& next = p[(i + 1) % n];
    const Eigen::Vector2d u = prev - p[i], v = next - p[i];
    (*angles_deg)[i] = std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v)) * kDegPerRad;
    (*sides_m)[i] = (next - p[i]).norm();
  }
}

}  // namespace

void MatcherOptions::Check() const {
  auto in = [](double v, double lo, double hi, bool lo_open, const char* name) {
    if (!(std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi)) {
      throw OptionError(StrCat(
          "matcher ", name, " must be in ", lo_open ? "(" : "[", lo, ", ", hi, "], got ", v));
    }
  };
  in(max_angle_deg, 0.0, 45.0, true, "max_angle_deg");
  in(max_distance_m, 0.0, 5000.0, true, "max_distance_m");
  in(search_sigma, 0.0, 10.0, true, "search_sigma");
  in(detection_sigma_m, 0.0, 20.0, true, "detection_sigma_m");
  in(pattern_distance_m, 0.0, 50.0, true, "pattern_distance_m");
  in(pattern_angle_deg, 0.0, 45.0, true, "pattern_angle_deg");
  in(max_rotation_deg, 0.0, 45.0, false, "max_rotation_deg");
  in(spline_tolerance_m, 0.0, 20.0, true, "spline_tolerance_m");
  in(min_spline_length_m, 0.0, 1000.0, true, "min_spline_length_m");
  in(spline_section_m, 10.0, 1000.0, false, "spline_section_m");
  in(straight_ratio, 0.0, 1.0, true, "straight_ratio");
  in(min_confirm_length_m, 0.0, 1000.0, false, "min_confirm_length_m");
  in(cache_margin_m, 0.0, 20000.0, false, "cache_margin_m");
  in(centreline_sigma_px, 0.0, 10.0, true, "centreline_sigma_px");
  in(branch_window_m, 0.0, 200.0, true, "branch_window_m");
  if (store_gsd_m != 0.0) in(store_gsd_m, 0.01, 100.0, false, "store_gsd_m");
  in(consensus_angle_deg, 0.0, 180.0, true, "consensus_angle_deg");
  in(one_intersection_max_gate_m, 0.0, 5000.0, false, "one_intersection_max_gate_m");
  if (consensus_min_pairs < 3 || consensus_min_pairs > 16) {
    throw OptionError(
        StrCat("matcher consensus_min_pairs must be in [3, 16], got ", consensus_min_pairs));
  }
  if (spline_min_sections < 1 || spline_min_sections > 8) {
    throw OptionError(
        StrCat("matcher spline_min_sections must be in [1, 8], got ", spline_min_sections));
  }
}

const char* ToString(MatchThread thread) {
  static const char* const kNames[] = {"none", "pattern", "intersection_spline", "spline"};
  const int i = static_cast<int>(thread);
  return i >= 0 && i < 4 ? kNames[i] : "?";
}

const char* ToString(MatchStatus status) {
  static const char* const kNames[] = {
      "fix", "no_features", "no_candidates", "ambiguous", "inconsistent"};
  const int i = static_cast<int>(status);
  return i >= 0 && i < 5 ? kNames[i] : "?";
}

struct Matcher::Impl {
  Impl(const store::Store& s, const geo::LocalNed& f, const MatcherOptions& o)
      : store(s), ned(f), options(o) {
    for (const store::SurveyRecord& r : store.Surveys()) survey_gsd_m[r.id] = r.gsd_m;
  }

  const store::Store& store;
  geo::LocalNed ned;
  MatcherOptions options;

  // The cached region: a circle about `centre`.
  bool have_region = false;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
  int64_t queries = 0;
  std::vector<MapIntersection> intersections;
  std::vector<MapRoad> roads;
  std::map<store::SurveyId, double> survey_gsd_m;

  // Per call.
  Eigen::Matrix2d gate_info = Eigen::Matrix2d::Identity();  // (P + s^2 I)^-1
  double gate_radius_m = 0.0;
  double frame_gsd_m = 0.0;
  double heading_sigma_deg = 0.0;
  double max_rotation_deg = 0.0;  // options' or search_sigma heading sigmas

  // One extraction's branch azimuth 1-sigma at GSD g, degrees (header).
  double BranchSigmaDeg(double g) const {
    return std::sqrt(2.0) * options.centreline_sigma_px * g / options.branch_window_m * kDegPerRad;
  }
  // The adaptive gate's q (header) for n differences with this mean and
  // spread (population standard deviation).
  double AngleGateQ(const MapIntersection& mi, int n, double mean_deg, double spread_deg) const {
    const double g_map = options.store_gsd_m > 0.0 ? options.store_gsd_m
                         : mi.gsd_m > 0.0          ? mi.gsd_m
                                                   : frame_gsd_m;
    const double g_frame = frame_gsd_m > 0.0 ? frame_gsd_m : g_map;
    const double s2 = std::pow(BranchSigmaDeg(g_frame), 2) + std::pow(BranchSigmaDeg(g_map), 2);
    const double h2 = heading_sigma_deg * heading_sigma_deg;
    const double sum = n * mean_deg;
    const double sum2 = n * (spread_deg * spread_deg + mean_deg * mean_deg);
    if (!(s2 > 0.0)) return 1e300;
    return (sum2 - h2 * sum * sum / (s2 + n * h2)) / s2;
  }

  void Refresh(const Eigen::Vector2d& c, double radius);
  bool InGate(const Eigen::Vector2d& d) const {
    return d.norm() < options.max_distance_m &&
           d.dot(gate_info * d) <= options.search_sigma * options.search_sigma;
  }
  // The descriptor gates (eq. 5-6); the mean signed azimuth difference map -
  // frame and its spread when they pass.
  bool IsCandidate(const GroundIntersection& g,
                   const MapIntersection& mi,
                   double* mean_signed_deg,
                   double* spread_deg) const {
    if (static_cast<int>(mi.azimuths_deg.size()) != g.n_branches()) return false;
    if (!InGate(mi.ne - g.position_ne_m)) return false;
    double mean_abs = 0.0;
    if (!AzimuthAgreement(
            g.branch_azimuths_deg, mi.azimuths_deg, &mean_abs, mean_signed_deg, spread_deg))
      return false;
    if (mean_abs < options.max_angle_deg) return true;
    // Within the descriptor's own uncertainty (header); never wider than the
    // options' 45 degree range.
    const int n = g.n_branches();
    return options.adaptive_angle_gate && mean_abs < 45.0 && n <= 8 &&
           AngleGateQ(mi, n, *mean_signed_deg, *spread_deg) <= kChi2_99[n - 1];
  }
  // A loose candidate (consensus_candidates): in the position gate, n_b
  // equal or one apart, the mean branch difference (over the fewer
  // branches, the other's best subset) < consensus_angle_deg.
  bool IsLooseCandidate(const GroundIntersection& g, const MapIntersection& mi) const {
    const int nm = static_cast<int>(mi.azimuths_deg.size()), ng = g.n_branches();
    if (std::abs(nm - ng) > 1 || ng == 0 || nm == 0 || !InGate(mi.ne - g.position_ne_m))
      return false;
    const std::vector<double>& more = nm > ng ? mi.azimuths_deg : g.branch_azimuths_deg;
    const std::vector<double>& fewer = nm > ng ? g.branch_azimuths_deg : mi.azimuths_deg;
    double best = 1e300;
    for (size_t drop = 0; drop < (nm == ng ? 1 : more.size()); ++drop) {
      std::vector<double> subset = more;
      if (nm != ng) subset.erase(subset.begin() + static_cast<std::ptrdiff_t>(drop));
      double mean_abs = 0, mean_signed = 0, spread = 0;
      if (AzimuthAgreement(fewer, subset, &mean_abs, &mean_signed, &spread))
        best = std::min(best, mean_abs);
    }
    return best < options.consensus_angle_deg;
  }
  // Why the frame's intersections have no candidate, for the log: how many
  // have a map intersection in the position gate, how many of those with
  // their n_b, and the least mean branch difference among them.
  std::string GateDiagnosis(const GroundFeatures& f) const {
    int near = 0, same_nb = 0;
    double best_deg = 1e300;
    for (const GroundIntersection& g : f.intersections) {
      bool any_near = false, any_nb = false;
      for (const MapIntersection& mi : intersections) {
        if (!InGate(mi.ne - g.position_ne_m)) continue;
        any_near = true;
        if (static_cast<int>(mi.azimuths_deg.size()) != g.n_branches()) continue;
        any_nb = true;
        double mean_abs = 0, mean_signed = 0, spread = 0;
        if (AzimuthAgreement(
                g.branch_azimuths_deg, mi.azimuths_deg, &mean_abs, &mean_signed, &spread))
          best_deg = std::min(best_deg, mean_abs);
      }
      near += any_near ? 1 : 0;
      same_nb += any_nb ? 1 : 0;
    }
    std::string out = StrCat(f.intersections.size(),
                             " intersections: ",
                             near,
                             " with a map one in the position gate, ",
                             same_nb,
                             " of its n_b");
    if (same_nb > 0) out += StrCat(", least mean branch difference ", best_deg, " deg");
    return out;
  }
  // RMS distance of points (transformed by x) to the nearest map centreline,
  // and the share of points within 2 tolerances.
  double RoadRms(const std::vector<Eigen::Vector2d>& pts, const Rigid& x, double* inside) const;

  MatchResult Pattern(const GroundFeatures& f, bool* ambiguous);
  // The pattern thread's associations over these candidates per frame
  // intersection; a fix needs a best association of min_pairs pairs.
  MatchResult Associate(const GroundFeatures& f,
                        const std::vector<std::vector<int>>& cand,
                        int min_pairs,
                        bool* ambiguous);
  // False with `why` set when no candidate is confirmed.
  bool OneIntersection(
      const GroundFeatures& f, int index, MatchResult* out, bool* ambiguous, std::string* why);
  MatchResult Spline(const GroundFeatures& f);
  void FixFromPoints(const std::vector<Eigen::Vector2d>& src,
                     const std::vector<Eigen::Vector2d>& dst,
                     const Rigid& x,
                     const Eigen::Vector2d& camera,
                     PositionFix* fix) const;
};

void Matcher::Impl::Refresh(const Eigen::Vector2d& c, double radius) {
  ++queries;
  have_region = true;
  centre = c;
  radius_m = std::min(radius, 0.9 * store::UncertaintyEllipse::kMaxSemiAxisM);
  const geo::Geodetic g = ned.GeodeticFromNed({c.x(), c.y(), 0.0});
  store::UncertaintyEllipse e;
  e.centre = {g.lon_deg, g.lat_deg};
  e.sigma = options.search_sigma;
  const double s = radius_m / options.search_sigma;
  e.covariance_en_m2 = Eigen::Matrix2d::Identity() * s * s;
  std::vector<store::IntersectionRecord> xs = store.QueryEllipse(e, options.survey);
  // One record per lineage: the newest survey's.
  std::map<int64_t, size_t> by_lineage;
  for (size_t i = 0; i < xs.size(); ++i) {
    const int64_t lineage =
        xs[i].lineage_id != store::kInvalidLineageId ? xs[i].lineage_id : xs[i].id;
    auto [it, inserted] = by_lineage.emplace(lineage, i);
    if (!inserted && xs[i].survey_id > xs[it->second].survey_id) it->second = i;
  }
  intersections.clear();
  intersections.reserve(by_lineage.size());
  for (const auto& [lineage, i] : by_lineage) {
    const store::IntersectionRecord& r = xs[i];
    MapIntersection m;
    const Eigen::Vector3d p =
        ned.NedFromGeodetic({r.position.lon_deg, r.position.lat_deg, r.height_m});
    // True north at the record, as an NED azimuth (meridian convergence).
    const Eigen::Vector3d q =
        ned.NedFromGeodetic({r.position.lon_deg, r.position.lat_deg + 1e-4, r.height_m});
    const double north_deg = std::atan2(q.y() - p.y(), q.x() - p.x()) * kDegPerRad;
    m.ne = p.head<2>();
    m.id = r.id;
    const auto gsd = survey_gsd_m.find(r.survey_id);
    m.gsd_m = gsd == survey_gsd_m.end() ? 0.0 : gsd->second;
    for (double a : r.branch_azimuths_deg) {
      m.azimuths_deg.push_back(Wrap360Deg(a + north_deg));
    }
    std::sort(m.azimuths_deg.begin(), m.azimuths_deg.end());
    intersections.push_back(std::move(m));
  }
  // Roads: the circle's bounding box, from its extreme points.
  store::LonLatBox box{1e9, 1e9, -1e9, -1e9};
  for (const Eigen::Vector2d& d : {Eigen::Vector2d(radius_m, radius_m),
                                   Eigen::Vector2d(-radius_m, -radius_m),
                                   Eigen::Vector2d(radius_m, -radius_m),
                                   Eigen::Vector2d(-radius_m, radius_m)}) {
    const geo::Geodetic q = ned.GeodeticFromNed({c.x() + d.x(), c.y() + d.y(), 0.0});
    box.lon_min_deg = std::min(box.lon_min_deg, q.lon_deg);
    box.lon_max_deg = std::max(box.lon_max_deg, q.lon_deg);
    box.lat_min_deg = std::min(box.lat_min_deg, q.lat_deg);
    box.lat_max_deg = std::max(box.lat_max_deg, q.lat_deg);
  }
  const std::vector<store::RoadRecord> rs = store.QueryRoadsBox(box, options.survey);
  roads.clear();
  roads.reserve(rs.size());
  for (const store::RoadRecord& r : rs) {
    MapRoad m;
    const double h = r.spline.origin_height_m;
    for (const store::LonLat& p : r.polyline)
      m.points.push_back(ned.NedFromGeodetic({p.lon_deg, p.lat_deg, h}).head<2>());
    if (m.points.size() < 2) continue;
    m.lo = m.hi = m.points[0];
    for (const auto& p : m.points) m.lo = m.lo.cwiseMin(p), m.hi = m.hi.cwiseMax(p);
    roads.push_back(std::move(m));
  }
}

double Matcher::Impl::RoadRms(const std::vector<Eigen::Vector2d>& pts,
                              const Rigid& x,
                              double* inside) const {
  const double far = 4.0 * options.spline_tolerance_m;
  double sum2 = 0.0;
  int within = 0;
  for (const Eigen::Vector2d& p0 : pts) {
    const Eigen::Vector2d p = x(p0);
    double best = far;
    for (const MapRoad& r : roads) {
      if ((p.array() < r.lo.array() - best).any() || (p.array() > r.hi.array() + best).any())
        continue;
      Eigen::Vector2d q, n;
      for (size_t k = 1; k < r.points.size(); ++k)
        best = std::min(best, SegmentDistance(p, r.points[k - 1], r.points[k], &q, &n));
    }
    sum2 += best * best;
    if (best <= 2.0 * options.spline_tolerance_m) ++within;
  }
  if (inside) *inside = pts.empty() ? 0.0 : static_cast<double>(within) / pts.size();
  return pts.empty() ? far : std::sqrt(sum2 / pts.size());
}

void Matcher::Impl::FixFromPoints(const std::vector<Eigen::Vector2d>& src,
                                  const std::vector<Eigen::Vector2d>& dst,
                                  const Rigid& x,
                                  const Eigen::Vector2d& camera,
                                  PositionFix* fix) const {
  const int n = static_cast<int>(src.size());
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& p : src) centroid += p;
  centroid /= n;
  double rss = 0.0, spread = 0.0;
  for (int i = 0; i < n; ++i) {
    rss += (dst[i] - x(src[i])).squaredNorm();
    spread += (src[i] - centroid).squaredNorm();
  }
  const double floor2 = options.detection_sigma_m * options.detection_sigma_m;
  const double s2 = n >= 3 ? std::max(floor2, rss / (2.0 * n - 3.0)) : floor2;
  const double g = 1.0 + 2.0 / n;
  const Eigen::Vector2d rho = Perp(camera - centroid);
  fix->dof = 2;
  fix->position_ne_m = x(camera);
  fix->covariance_ne_m2 =
      g * s2 * (Eigen::Matrix2d::Identity() / n + rho * rho.transpose() / std::max(spread, 1e-6));
  fix->has_heading = true;
  fix->heading_correction_deg = x.angle_deg();
  fix->heading_sigma_deg = std::sqrt(g * s2 / std::max(spread, 1e-6)) * kDegPerRad;
}

MatchResult Matcher::Impl::Pattern(const GroundFeatures& f, bool* ambiguous) {
  *ambiguous = false;
  const int nf = static_cast<int>(f.intersections.size());
  // Candidates per frame intersection (eq. 5-6); with consensus_candidates
  // also the loose ones (the position gate and n_b within one).
  std::vector<std::vector<int>> cand(nf), loose(nf);
  bool any = false, any_loose = false;
  for (int i = 0; i < nf; ++i) {
    const GroundIntersection& g = f.intersections[i];
    for (int m = 0; m < static_cast<int>(intersections.size()); ++m) {
      double mean_signed = 0, spread = 0;
      if (IsCandidate(g, intersections[m], &mean_signed, &spread)) {
        cand[i].push_back(m);
        loose[i].push_back(m);
        any = true;
      } else if (options.consensus_candidates && IsLooseCandidate(g, intersections[m])) {
        loose[i].push_back(m);
        any_loose = true;
      }
    }
  }
  MatchResult out;
  out.thread = MatchThread::kPattern;
  if (!any && !any_loose) {
    out.status = MatchStatus::kNoCandidates;
    out.reason = "no map intersection within the gates (" + GateDiagnosis(f) + ")";
    return out;
  }
  if (any) {
    out = Associate(f, cand, 2, ambiguous);
    if (out.status == MatchStatus::kFix || *ambiguous || !any_loose) return out;
  } else {
    out.reason = "no map intersection within the gates (" + GateDiagnosis(f) + ")";
  }
  // The descriptor gates found no pattern: geometric consensus of
  // consensus_min_pairs loose candidates may.
  MatchResult c = Associate(f, loose, options.consensus_min_pairs, ambiguous);
  if (c.status == MatchStatus::kFix || *ambiguous) return c;
  out.status = any ? out.status : MatchStatus::kNoCandidates;
  out.reason += " | consensus: " + c.reason;
  return out;
}

MatchResult Matcher::Impl::Associate(const GroundFeatures& f,
                                     const std::vector<std::vector<int>>& cand,
                                     int min_pairs,
                                     bool* ambiguous) {
  MatchResult out;
  out.thread = MatchThread::kPattern;
  const int nf = static_cast<int>(f.intersections.size());
  struct Pair {
    int frame, map;
  };
  std::vector<Pair> pairs;
  for (int i = 0; i < nf; ++i)
    for (int m : cand[i]) pairs.push_back({i, m});
  const double tol = options.pattern_distance_m;
  // Hypotheses from two pairs; associations by their pair sets.
  struct Association {
    std::vector<Pair> pairs;
    Rigid x;
    double rms = 0.0;
    Eigen::Vector2d camera_fix;
  };
  std::vector<Association> kept;
  std::map<std::vector<std::pair<int, int>>, bool> seen;
  for (size_t a = 0; a < pairs.size(); ++a) {
    for (size_t b = a + 1; b < pairs.size(); ++b) {
      const Pair& p = pairs[a];
      const Pair& q = pairs[b];
      if (p.frame == q.frame || p.map == q.map) continue;
      const Eigen::Vector2d df =
          f.intersections[q.frame].position_ne_m - f.intersections[p.frame].position_ne_m;
      const Eigen::Vector2d dm = intersections[q.map].ne - intersections[p.map].ne;
      if (std::abs(df.norm() - dm.norm()) > tol) continue;
      Rigid x =
          Umeyama({f.intersections[p.frame].position_ne_m, f.intersections[q.frame].position_ne_m},
                  {intersections[p.map].ne, intersections[q.map].ne});
      // Collect, refit.
      std::vector<Pair> set;
      for (int iter = 0; iter < 3; ++iter) {
        if (std::abs(x.angle_deg()) > max_rotation_deg) break;
        std::vector<Pair> next;
        std::vector<char> used(intersections.size(), 0);
        for (int i = 0; i < nf; ++i) {
          int best = -1;
          double best_d = tol;
          for (int m : cand[i]) {
            const double d = (intersections[m].ne - x(f.intersections[i].position_ne_m)).norm();
            if (d <= best_d && !used[m]) best_d = d, best = m;
          }
          if (best >= 0) {
            used[best] = 1;
            next.push_back({i, best});
          }
        }
        set = std::move(next);
        if (set.size() < 2) break;
        std::vector<Eigen::Vector2d> src, dst;
        for (const Pair& s : set) {
          src.push_back(f.intersections[s.frame].position_ne_m);
          dst.push_back(intersections[s.map].ne);
        }
        x = Umeyama(src, dst);
      }
      if (set.size() < 2 || std::abs(x.angle_deg()) > max_rotation_deg) continue;
      std::vector<std::pair<int, int>> key;
      for (const Pair& s : set) key.push_back({s.frame, s.map});
      if (!seen.emplace(key, true).second) continue;
      // The polygon check (eq. 7-8), vertices in angular order about the
      // frame points' centroid.
      std::vector<Eigen::Vector2d> src, dst;
      for (const Pair& s : set) {
        src.push_back(f.intersections[s.frame].position_ne_m);
        dst.push_back(intersections[s.map].ne);
      }
      bool ok = true;
      double rss = 0.0;
      for (size_t k = 0; k < src.size(); ++k) {
        const double r = (dst[k] - x(src[k])).norm();
        rss += r * r;
        ok = ok && r <= tol;
      }
      if (src.size() >= 3 && ok) {
        Eigen::Vector2d c = Eigen::Vector2d::Zero();
        for (const auto& s : src) c += s;
        c /= static_cast<double>(src.size());
        std::vector<size_t> order(src.size());
        std::iota(order.begin(), order.end(), 0);
        std::sort(order.begin(), order.end(), [&](size_t u, size_t v) {
          return std::atan2(src[u].y() - c.y(), src[u].x() - c.x()) <
                 std::atan2(src[v].y() - c.y(), src[v].x() - c.x());
        });
        std::vector<Eigen::Vector2d> ps, pm;
        for (size_t k : order) ps.push_back(src[k]), pm.push_back(dst[k]);
        std::vector<double> as, am, ss, sm;
        PolygonShape(ps, &as, &ss);
        PolygonShape(pm, &am, &sm);
        const size_t n = ps.size();
        for (size_t k = 0; k < n && ok; ++k) {
          const double shorter = std::min(ss[k], ss[(k + n - 1) % n]);
          const double angle_tol =
              options.pattern_angle_deg + std::atan2(tol, std::max(shorter, 1e-6)) * kDegPerRad;
          ok = std::abs(ss[k] - sm[k]) <= tol &&
               std::abs(SignedAngleDifferenceDeg(as[k], am[k])) <= angle_tol;
        }
      }
      if (!ok) continue;
      Association assoc;
      assoc.pairs = set;
      assoc.x = x;
      assoc.rms = std::sqrt(rss / src.size());
      assoc.camera_fix = x(f.camera_ground_ne_m);
      kept.push_back(std::move(assoc));
    }
  }
  if (kept.empty()) {
    out.status = MatchStatus::kInconsistent;
    out.reason = "no two intersections form the pattern of their candidates";
    return out;
  }
  size_t best = 0;
  for (size_t k = 1; k < kept.size(); ++k) {
    if (kept[k].pairs.size() > kept[best].pairs.size() ||
        (kept[k].pairs.size() == kept[best].pairs.size() && kept[k].rms < kept[best].rms))
      best = k;
  }
  if (static_cast<int>(kept[best].pairs.size()) < min_pairs) {
    out.status = MatchStatus::kInconsistent;
    out.reason = StrCat(
        "the best association has ", kept[best].pairs.size(), " pairs, ", min_pairs, " needed");
    return out;
  }
  // Rivals: associations of at least half the best's pairs (and two) that
  // put the camera elsewhere. A pair of coincidences beside a pattern of ten
  // is not a rival; a grid shifted by one block (half the pairs) is. In the
  // consensus search (min_pairs > 2) a subset of the best's pairs is the
  // same association fitted to fewer points, not a rival.
  auto subset_of_best = [&](const Association& k) {
    for (const Pair& p : k.pairs) {
      bool in = false;
      for (const Pair& q : kept[best].pairs) in = in || (p.frame == q.frame && p.map == q.map);
      if (!in) return false;
    }
    return true;
  };
  for (size_t k = 0; k < kept.size(); ++k) {
    if (k != best && 2 * kept[k].pairs.size() >= kept[best].pairs.size() &&
        (kept[k].camera_fix - kept[best].camera_fix).norm() > tol &&
        !(min_pairs > 2 && subset_of_best(kept[k]))) {
      *ambiguous = true;
      out.status = MatchStatus::kAmbiguous;
      out.reason = StrCat(kept.size(),
                          " pattern associations, ",
                          kept[best].pairs.size(),
                          " and ",
                          kept[k].pairs.size(),
                          " pairs, fixes ",
                          (kept[k].camera_fix - kept[best].camera_fix).norm(),
                          " m apart");
      return out;
    }
  }
  const Association& a = kept[best];
  // Most of the intersections that have candidates must agree: two pairs fit
  // any rigid transform, so a pattern of two among many is no evidence (a
  // mirrored pattern matches two by two).
  int with_candidates = 0;
  for (const auto& c : cand) with_candidates += c.empty() ? 0 : 1;
  if (2 * static_cast<int>(a.pairs.size()) <= with_candidates && a.pairs.size() < 3) {
    out.status = MatchStatus::kInconsistent;
    out.reason = StrCat("only ",
                        a.pairs.size(),
                        " of ",
                        with_candidates,
                        " intersections with candidates form a pattern");
    return out;
  }
  std::vector<Eigen::Vector2d> src, dst;
  for (const Pair& s : a.pairs) {
    src.push_back(f.intersections[s.frame].position_ne_m);
    dst.push_back(intersections[s.map].ne);
    out.pairs.push_back({src.back(), dst.back(), intersections[s.map].id});
  }
  FixFromPoints(src, dst, a.x, f.camera_ground_ne_m, &out.fix);
  // Loose candidates' positions carry the two extractions' offsets (1-3 m
  // on Joplin), which over a few tens of metres turn the rotation by
  // degrees: a consensus fix measures no heading (its position's
  // covariance keeps the rotation's lever).
  if (min_pairs > 2) out.fix.has_heading = false;
  out.status = MatchStatus::kFix;
  out.matched = static_cast<int>(a.pairs.size());
  return out;
}

bool Matcher::Impl::OneIntersection(
    const GroundFeatures& f, int index, MatchResult* out, bool* ambiguous, std::string* why) {
  const GroundIntersection& g = f.intersections[index];
  if (options.one_intersection_max_gate_m > 0.0 &&
      gate_radius_m > options.one_intersection_max_gate_m) {
    *why = StrCat(
        "the position gate (", gate_radius_m, " m) is wider than one_intersection_max_gate_m");
    return false;
  }
  // The roads leaving it, long enough to confirm.
  std::vector<const GroundRoad*> attached;
  for (const GroundRoad& r : f.roads) {
    if ((r.from_intersection == index || r.to_intersection == index) &&
        r.length_m >= options.min_confirm_length_m)
      attached.push_back(&r);
  }
  if (attached.empty()) {
    *why = "no road of min_confirm_length_m leaves the intersection";
    return false;
  }
  const size_t need = std::min<size_t>(2, attached.size());
  int candidates = 0;
  struct Confirmed {
    int map;
    Rigid x;
    double mean_signed, spread;
    int roads;
  };
  std::vector<Confirmed> confirmed;
  for (int m = 0; m < static_cast<int>(intersections.size()); ++m) {
    const MapIntersection& mi = intersections[m];
    double mean_signed = 0, spread = 0;
    if (!IsCandidate(g, mi, &mean_signed, &spread)) continue;
    const Rigid x = RotationAbout(g.position_ne_m, mi.ne, mean_signed);
    ++candidates;
    size_t ok = 0;
    for (const GroundRoad* r : attached) {
      double inside = 0.0;
      if (RoadRms(r->centreline_ne_m, x, &inside) <= options.spline_tolerance_m && inside >= 0.8)
        ++ok;
    }
    if (ok >= need) confirmed.push_back({m, x, mean_signed, spread, static_cast<int>(ok)});
  }
  if (confirmed.empty()) {
    if (candidates == 0) {
      GroundFeatures one;
      one.intersections = {g};
      *why = "no map intersection within the gates (" + GateDiagnosis(one) + ")";
    } else {
      *why = StrCat(candidates, " candidates, none confirmed by the intersection's roads");
    }
    return false;
  }
  for (size_t k = 1; k < confirmed.size(); ++k) {
    if ((confirmed[k].x(f.camera_ground_ne_m) - confirmed[0].x(f.camera_ground_ne_m)).norm() >
        options.pattern_distance_m) {
      *ambiguous = true;
      return false;
    }
  }
  const Confirmed& c = confirmed[0];
  const MapIntersection& mi = intersections[c.map];
  out->thread = MatchThread::kIntersectionSpline;
  out->status = MatchStatus::kFix;
  out->matched = 1 + c.roads;
  out->pairs = {{g.position_ne_m, mi.ne, mi.id}};
  PositionFix& fix = out->fix;
  const double s2 = options.detection_sigma_m * options.detection_sigma_m;
  const double g3 = 3.0;  // g = 1 + 2 / N for N = 1
  fix.dof = 2;
  fix.position_ne_m = f.camera_ground_ne_m + (mi.ne - g.position_ne_m);
  fix.covariance_ne_m2 = g3 * s2 * Eigen::Matrix2d::Identity();
  fix.heading_lever_ne_m = g.position_ne_m - f.camera_ground_ne_m;
  // The branch azimuths' heading, a measurement of its own (not applied to
  // the position): 1-1.3 deg off on the synthetic town, so at least 2 deg
  // before the sqrt(n_b).
  fix.has_heading = true;
  fix.heading_correction_deg = c.mean_signed;
  fix.heading_sigma_deg = std::max(kMinBranchHeadingSigmaDeg, c.spread) / std::sqrt(g.n_branches());
  return true;
}

MatchResult Matcher::Impl::Spline(const GroundFeatures& f) {
  MatchResult out;
  out.thread = MatchThread::kSpline;
  struct Section {
    const GroundRoad* road;
    std::vector<Eigen::Vector2d> points;
    double turn_deg = 0.0;
    double length_m = 0.0;
  };
  std::vector<Section> sections;
  for (const GroundRoad& r : f.roads) {
    if (r.length_m < options.min_spline_length_m || r.centreline_ne_m.size() < 3) continue;
    const auto& p = r.centreline_ne_m;
    // Arc length and heading along the centreline.
    std::vector<double> s(p.size(), 0.0), heading(p.size() - 1);
    for (size_t k = 1; k < p.size(); ++k) s[k] = s[k - 1] + (p[k] - p[k - 1]).norm();
    for (size_t k = 0; k + 1 < p.size(); ++k) {
      heading[k] = std::atan2(p[k + 1].y() - p[k].y(), p[k + 1].x() - p[k].x()) * kDegPerRad;
    }
    // The window of spline_section_m with the largest turning.
    Section best;
    best.road = &r;
    double best_turn = -1.0;
    size_t bi = 0, bj = p.size() - 1;
    size_t j = 0;
    for (size_t i = 0; i < p.size(); ++i) {
      while (j + 1 < p.size() && s[j] - s[i] < options.spline_section_m) ++j;
      if (j <= i + 1) break;
      double turn = 0.0, lo = 0.0, hi = 0.0;
      for (size_t k = i + 1; k < j; ++k) {
        turn += SignedAngleDifferenceDeg(heading[k], heading[k - 1]);
        lo = std::min(lo, turn), hi = std::max(hi, turn);
      }
      if (hi - lo > best_turn) best_turn = hi - lo, bi = i, bj = j;
      if (j + 1 == p.size()) break;
    }
    best.points.assign(p.begin() + bi, p.begin() + bj + 1);
    best.turn_deg = std::max(0.0, best_turn);
    best.length_m = s[bj] - s[bi];
    sections.push_back(std::move(best));
  }
  if (sections.empty()) {
    out.status = MatchStatus::kNoFeatures;
    out.reason = "no road long enough for spline matching";
    return out;
  }
  std::sort(sections.begin(), sections.end(), [](const Section& a, const Section& b) {
    return a.turn_deg != b.turn_deg ? a.turn_deg > b.turn_deg : a.length_m > b.length_m;
  });
  // The most promising sections only: ICP from a grid of starts costs about
  // 0.1-1 ms a section.
  if (sections.size() > kMaxSplineSections) sections.resize(kMaxSplineSections);
  // Subsample sections to about one point per 2 m (ICP cost).
  for (Section& sec : sections) {
    std::vector<Eigen::Vector2d> sub;
    double since = 1e9;
    for (size_t k = 0; k < sec.points.size(); ++k) {
      if (k > 0) since += (sec.points[k] - sec.points[k - 1]).norm();
      if (since >= 2.0 || k + 1 == sec.points.size()) sub.push_back(sec.points[k]), since = 0.0;
    }
    sec.points = std::move(sub);
  }

  struct Solution {
    Eigen::Vector2d t;
    Eigen::Matrix2d a;  // sum of n n^T
    double rms;
  };
  bool any_candidates = false, any_ambiguous = false;
  // Each section's unique solution (sections are one per road).
  struct SectionFit {
    MatchResult m;
    Eigen::Vector2d t;
    bool straight;
    Eigen::Vector2d normal;  // straight: the constrained direction
  };
  std::vector<SectionFit> fits;
  const double r = gate_radius_m;
  // Starts every 1.5 tolerances (ICP across a road converges from half a road
  // spacing), at most 13 x 13 of them when the gate is wide.
  const double step = std::max({1.0, 1.5 * options.spline_tolerance_m, 2.0 * r / 12.0});
  for (const Section& sec : sections) {
    // Map segments near the section (its box grown by the gate and a margin).
    Eigen::Vector2d lo = sec.points[0], hi = sec.points[0];
    for (const auto& p : sec.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const double grow = r + 4.0 * options.spline_tolerance_m;
    std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> segs;
    for (const MapRoad& m : roads) {
      if ((m.hi.array() < lo.array() - grow).any() || (m.lo.array() > hi.array() + grow).any())
        continue;
      for (size_t k = 1; k < m.points.size(); ++k) {
        const Eigen::Vector2d a = m.points[k - 1], b = m.points[k];
        if ((a.cwiseMax(b).array() < lo.array() - grow).any() ||
            (a.cwiseMin(b).array() > hi.array() + grow).any())
          continue;
        segs.push_back({a, b});
      }
    }
    if (segs.empty()) continue;
    any_candidates = true;
    std::vector<Solution> solutions;
    for (double dx = -r; dx <= r + 1e-9; dx += step) {
      for (double dy = -r; dy <= r + 1e-9; dy += step) {
        Eigen::Vector2d t(dx, dy);
        if (!InGate(t)) continue;
        Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
        double rms = 1e9;
        for (int iter = 0; iter < 15; ++iter) {
          a.setZero();
          Eigen::Vector2d b = Eigen::Vector2d::Zero();
          double sum2 = 0.0;
          int used = 0;
          for (const Eigen::Vector2d& p0 : sec.points) {
            const Eigen::Vector2d p = p0 + t;
            double best = 1e9;
            Eigen::Vector2d bq = Eigen::Vector2d::Zero(), bn = Eigen::Vector2d::UnitX();
            for (const auto& [sa, sb] : segs) {
              Eigen::Vector2d q, n;
              const double d = SegmentDistance(p, sa, sb, &q, &n);
              if (d < best) best = d, bq = q, bn = n;
            }
            if (best > 4.0 * options.spline_tolerance_m) continue;
            ++used;
            sum2 += best * best;
            // The normal of the closest point (an end of a segment: along p - q).
            if (best > 1e-9) bn = (p - bq) / best;
            a += bn * bn.transpose();
            b += bn * bn.dot(bq - p);
          }
          if (used < 0.8 * sec.points.size()) {
            rms = 1e9;
            break;
          }
          rms = std::sqrt(sum2 / used);
          // Gauss-Newton step of the translation, damped along the weak axis.
          const Eigen::Vector2d dt =
              (a + 1e-3 * a.trace() * Eigen::Matrix2d::Identity()).ldlt().solve(b);
          t += dt;
          if (dt.norm() < 0.01) break;
        }
        if (rms <= options.spline_tolerance_m && InGate(t)) solutions.push_back({t, a, rms});
      }
    }
    if (solutions.empty()) continue;
    // Straight or curved, from the best solution's information matrix.
    const Solution* best = &solutions[0];
    for (const Solution& s : solutions)
      if (s.rms < best->rms) best = &s;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(best->a);
    const double ratio = eig.eigenvalues()(0) / std::max(eig.eigenvalues()(1), 1e-12);
    const Eigen::Vector2d normal = eig.eigenvectors().col(1).normalized();
    const bool is_straight = ratio < options.straight_ratio;
    // Cluster the solutions: 2 dof by translation, 1 dof by the across offset.
    bool distinct = false;
    for (const Solution& s : solutions) {
      const Eigen::Vector2d d = s.t - best->t;
      const double apart = is_straight ? std::abs(d.dot(normal)) : d.norm();
      if (apart > options.pattern_distance_m) distinct = true;
    }
    if (distinct) {
      any_ambiguous = true;
      continue;
    }
    MatchResult m;
    m.thread = MatchThread::kSpline;
    m.status = MatchStatus::kFix;
    m.matched = 1;
    const Eigen::Vector2d mid = sec.points[sec.points.size() / 2];
    m.pairs = {{mid, mid + best->t, 0}};
    const double s2 =
        std::max(options.detection_sigma_m * options.detection_sigma_m, best->rms * best->rms);
    const double n_indep = std::max(1.0, sec.length_m / 10.0);
    const double n = static_cast<double>(sec.points.size());
    const double g = 1.0 + 2.0 / n_indep;
    PositionFix& fix = m.fix;
    fix.has_heading = false;
    if (is_straight) {
      fix.dof = 1;
      fix.constrained_direction_ne = normal;
      fix.variance_m2 = g * s2 / n_indep;
      // Only the across-track component is measured; along-track stays at
      // the prediction.
      fix.position_ne_m = f.camera_ground_ne_m + normal * normal.dot(best->t);
      fix.covariance_ne_m2 = Eigen::Matrix2d::Identity() * fix.variance_m2;
    } else {
      fix.dof = 2;
      fix.position_ne_m = f.camera_ground_ne_m + best->t;
      fix.covariance_ne_m2 = g * s2 * (best->a * n_indep / n).inverse();
    }
    fits.push_back({std::move(m), best->t, is_straight, normal});
  }
  // Agreement: a section's solution counts only when another road's section
  // puts the frame at the same place (within pattern_distance_m; along a
  // straight section's normal only), so a fit that settled near the
  // prediction on a wrong road is not fused alone.
  const double tol = options.pattern_distance_m;
  auto agree = [&](const SectionFit& a, const SectionFit& b) {
    const Eigen::Vector2d d = a.t - b.t;
    if (a.straight && b.straight) {
      // Crossing straight sections say nothing about each other (each
      // solution's along-road component is arbitrary); parallel ones must
      // have the same across offset.
      return std::abs(a.normal.dot(b.normal)) >= kParallelCos && std::abs(a.normal.dot(d)) <= tol;
    }
    if (a.straight) return std::abs(a.normal.dot(d)) <= tol;
    if (b.straight) return std::abs(b.normal.dot(d)) <= tol;
    return d.norm() <= tol;
  };
  auto supporters = [&](size_t i) {
    int n = 1;
    for (size_t j = 0; j < fits.size(); ++j)
      if (j != i && agree(fits[i], fits[j])) ++n;
    return n;
  };
  const int need = std::max(1, options.spline_min_sections);
  // A curved section first (by turning, as sorted); then the straight one
  // of least variance.
  for (size_t i = 0; i < fits.size(); ++i) {
    if (fits[i].straight) continue;
    const int n = supporters(i);
    if (n >= need) {
      fits[i].m.matched = n;
      return fits[i].m;
    }
  }
  // Two straight sections crossing at more than 30 degrees: each fixes the
  // offset across itself, together both directions (the intersection of
  // their normal constraints), unless another fitted section disagrees.
  {
    int best_i = -1, best_j = -1;
    double best_var = 1e300;
    Eigen::Vector2d best_t = Eigen::Vector2d::Zero();
    Eigen::Matrix2d best_cov = Eigen::Matrix2d::Identity();
    for (size_t i = 0; i < fits.size(); ++i) {
      for (size_t j = i + 1; j < fits.size(); ++j) {
        const SectionFit& a = fits[i];
        const SectionFit& b = fits[j];
        if (!a.straight || !b.straight || std::abs(a.normal.dot(b.normal)) >= kParallelCos)
          continue;
        Eigen::Matrix2d n;
        n.row(0) = a.normal.transpose();
        n.row(1) = b.normal.transpose();
        const Eigen::Vector2d t =
            n.inverse() * Eigen::Vector2d(a.normal.dot(a.t), b.normal.dot(b.t));
        if (!InGate(t)) continue;
        bool disagreed = false;
        for (size_t k = 0; k < fits.size() && !disagreed; ++k) {
          if (k == i || k == j) continue;
          const Eigen::Vector2d d = fits[k].t - t;
          disagreed = fits[k].straight ? std::abs(fits[k].normal.dot(d)) > tol : d.norm() > tol;
        }
        if (disagreed) continue;
        const Eigen::Matrix2d info = a.normal * a.normal.transpose() / a.m.fix.variance_m2 +
                                     b.normal * b.normal.transpose() / b.m.fix.variance_m2;
        const Eigen::Matrix2d cov = info.inverse();
        if (cov.trace() < best_var) {
          best_var = cov.trace();
          best_i = static_cast<int>(i), best_j = static_cast<int>(j);
          best_t = t;
          best_cov = cov;
        }
      }
    }
    // Every other fitted section agrees with it (none disagreed).
    if (best_i >= 0 && static_cast<int>(fits.size()) >= need) {
      MatchResult m = fits[best_i].m;
      const Eigen::Vector2d mid_a = fits[best_i].m.pairs[0].frame_ne_m;
      const Eigen::Vector2d mid_b = fits[best_j].m.pairs[0].frame_ne_m;
      m.pairs = {{mid_a, mid_a + best_t, 0}, {mid_b, mid_b + best_t, 0}};
      m.matched = static_cast<int>(fits.size());
      m.fix.dof = 2;
      m.fix.position_ne_m = f.camera_ground_ne_m + best_t;
      m.fix.covariance_ne_m2 = best_cov;
      m.fix.variance_m2 = 1.0;
      return m;
    }
  }
  const SectionFit* straight = nullptr;
  int straight_support = 0;
  for (size_t i = 0; i < fits.size(); ++i) {
    if (!fits[i].straight) continue;
    const int n = supporters(i);
    if (n >= need && (!straight || fits[i].m.fix.variance_m2 < straight->m.fix.variance_m2)) {
      straight = &fits[i];
      straight_support = n;
    }
  }
  if (straight) {
    MatchResult m = straight->m;
    m.matched = straight_support;
    return m;
  }
  out.status = any_ambiguous    ? MatchStatus::kAmbiguous
               : any_candidates ? MatchStatus::kInconsistent
                                : MatchStatus::kNoCandidates;
  out.reason = any_ambiguous    ? "a road section fits the map in more than one place"
               : !fits.empty()  ? "no second road section agrees with the fit"
               : any_candidates ? "no road section fits a map centreline"
                                : "no map road near the frame's roads";
  return out;
}

Matcher::Matcher(const store::Store& store,
                 const geo::LocalNed& frame,
                 const MatcherOptions& options) {
  options.Check();
  impl_ = std::make_unique<Impl>(store, frame, options);
}

Matcher::~Matcher() = default;

int64_t Matcher::region_queries() const { return impl_->queries; }
int Matcher::cached_intersections() const { return static_cast<int>(impl_->intersections.size()); }
int Matcher::cached_roads() const { return static_cast<int>(impl_->roads.size()); }

MatchResult Matcher::Match(const GroundFeatures& features,
                           const Eigen::Vector2d& predicted_position_ne_m,
                           const Eigen::Matrix2d& position_covariance_ne_m2,
                           double heading_sigma_deg) {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  SURVEY_CHECK(position_covariance_ne_m2.allFinite() &&
               position_covariance_ne_m2.determinant() >= 0.0 &&
               position_covariance_ne_m2.trace() >= 0.0)
      << "position covariance must be finite and positive semi-definite";
  MatchResult out;
  out.detected = static_cast<int>(features.intersections.size() + features.roads.size());
  if (out.detected == 0) {
    out.status = MatchStatus::kNoFeatures;
    out.reason = "nothing detected in the frame";
    return out;
  }
  const MatcherOptions& o = m.options;
  const Eigen::Matrix2d gate_cov = position_covariance_ne_m2 + o.detection_sigma_m *
                                                                   o.detection_sigma_m *
                                                                   Eigen::Matrix2d::Identity();
  m.gate_info = gate_cov.inverse();
  const double major =
      std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(gate_cov).eigenvalues().maxCoeff());
  m.gate_radius_m = std::min(o.max_distance_m, o.search_sigma * major);
  SURVEY_CHECK(std::isfinite(heading_sigma_deg) && heading_sigma_deg >= 0.0)
      << "heading sigma must be finite and >= 0, got " << heading_sigma_deg;
  m.frame_gsd_m = features.gsd_m;
  m.heading_sigma_deg = heading_sigma_deg;
  m.max_rotation_deg = o.adaptive_angle_gate
                           ? std::max(o.max_rotation_deg, o.search_sigma * heading_sigma_deg)
                           : o.max_rotation_deg;

  // The region needed: every feature plus the gate, about the prediction.
  double reach = 0.0;
  for (const GroundIntersection& g : features.intersections)
    reach = std::max(reach, (g.position_ne_m - predicted_position_ne_m).norm());
  for (const GroundRoad& r : features.roads)
    for (const auto& p : r.centreline_ne_m)
      reach = std::max(reach, (p - predicted_position_ne_m).norm());
  const double needed = reach + m.gate_radius_m + 4.0 * o.spline_tolerance_m;
  if (!m.have_region || (predicted_position_ne_m - m.centre).norm() + needed > m.radius_m) {
    m.Refresh(predicted_position_ne_m, needed + o.cache_margin_m);
  }
  const auto t1 = Clock::now();
  out.query_ms = MsBetween(t0, t1);

  bool ambiguous = false;
  MatchResult r;
  if (features.intersections.size() >= 2) {
    r = m.Pattern(features, &ambiguous);
    if (r.status != MatchStatus::kFix && !ambiguous) {
      // No pattern: each intersection with its roads (best-supported first
      // is not known; take the first that confirms uniquely).
      std::string singly;
      for (int i = 0; i < static_cast<int>(features.intersections.size()) && !ambiguous; ++i) {
        MatchResult one;
        std::string why;
        if (m.OneIntersection(features, i, &one, &ambiguous, &why)) {
          r = one;
          break;
        }
        if (i < 3) singly += StrCat(i == 0 ? "" : "; ", "#", i, ": ", why);
      }
      if (r.status != MatchStatus::kFix && !ambiguous) r.reason += " | one by one: " + singly;
      if (ambiguous) {
        r.status = MatchStatus::kAmbiguous;
        r.thread = MatchThread::kIntersectionSpline;
        r.reason = "an intersection's roads confirm more than one candidate";
      }
    }
  } else if (features.intersections.size() == 1) {
    r.thread = MatchThread::kIntersectionSpline;
    std::string why;
    if (!m.OneIntersection(features, 0, &r, &ambiguous, &why)) {
      r.status = ambiguous ? MatchStatus::kAmbiguous : MatchStatus::kNoCandidates;
      r.reason = ambiguous ? "the intersection's roads confirm more than one candidate"
                           : "no candidate confirmed by the intersection's roads: " + why;
    }
  }
  if (r.status != MatchStatus::kFix && !ambiguous && !features.roads.empty()) {
    MatchResult s = m.Spline(features);
    // Keep the intersection thread's verdict when the roads say nothing new.
    if (s.status == MatchStatus::kFix || s.status == MatchStatus::kAmbiguous ||
        r.thread == MatchThread::kNone) {
      if (r.thread != MatchThread::kNone && s.status != MatchStatus::kFix)
        s.reason += " | intersections: " + r.reason;
      r = s;
    }
  }
  if (r.thread == MatchThread::kNone && r.status == MatchStatus::kNoFeatures) {
    r.reason = "nothing to match";
  }
  r.detected = out.detected;
  r.query_ms = out.query_ms;
  r.match_ms = MsBetween(t1, Clock::now());
  if (r.status != MatchStatus::kFix) {
    r.fix = PositionFix();
    r.pairs.clear();
    r.matched = 0;
  }
  return r;
}

}  // namespace survey::nav

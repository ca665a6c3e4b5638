#include "survey/nav/matcher.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "survey/util/error.h"

#include "nav/nav_support.h"
#include "test_support.h"

namespace survey::nav {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Map features in NED, written to a store through LocalNed.
struct MapX {
  Eigen::Vector2d ne;
  std::vector<double> azimuths_deg;
};

const geo::LocalNed& Ned() {
  static const geo::LocalNed ned(geo::Geodetic{-94.5, 37.08, 300.0});
  return ned;
}

store::LonLat LonLatOf(const Eigen::Vector2d& ne) {
  const geo::Geodetic g = Ned().GeodeticFromNed({ne.x(), ne.y(), 0.0});
  return {g.lon_deg, g.lat_deg};
}

class MapStore {
 public:
  MapStore() {
    static int n = 0;
    path_ = ::testing::TempDir() + "/matcher_" + std::to_string(::getpid()) + "_" +
            std::to_string(n++) + ".gpkg";
    std::filesystem::remove(path_);
  }
  ~MapStore() { std::filesystem::remove(path_); }

  // One survey with these intersections and roads (NED polylines); a second
  // call adds another survey to the same store.
  const store::Store& Write(const std::vector<MapX>& xs,
                            const std::vector<std::vector<Eigen::Vector2d>>& roads = {}) {
    if (!store_) store_ = std::make_unique<store::Store>(path_, store::OpenMode::kCreate);
    const store::SurveyId id =
        store_->CreateSurvey(testing::MapSurvey("map" + std::to_string(surveys_++), "EPSG:4326"));
    std::vector<store::IntersectionRecord> records;
    for (const MapX& x : xs) {
      store::IntersectionRecord r;
      r.position = LonLatOf(x.ne);
      r.height_m = Ned().GeodeticFromNed({x.ne.x(), x.ne.y(), 0.0}).height_m;
      std::vector<double> az = x.azimuths_deg;
      for (double& a : az) a = std::fmod(a + 360.0, 360.0);
      std::sort(az.begin(), az.end());
      for (size_t k = 0; k < az.size(); ++k) {
        r.branch_azimuths_deg.push_back(az[k]);
        r.angle_gaps_deg.push_back(k + 1 < az.size() ? az[k + 1] - az[k] : az[0] + 360 - az[k]);
        r.branch_widths_m.push_back(8.0);
      }
      records.push_back(std::move(r));
    }
    std::vector<store::RoadRecord> rs;
    for (const auto& line : roads) {
      store::RoadRecord r;
      for (const auto& p : line) r.polyline.push_back(LonLatOf(p));
      r.width_m = 8.0;
      double len = 0.0;
      for (size_t k = 1; k < line.size(); ++k) len += (line[k] - line[k - 1]).norm();
      r.length_m = len;
      r.spline.origin = r.polyline[0];
      rs.push_back(std::move(r));
    }
    last_ = store_->WriteTile(id, "t", records, rs);
    return *store_;
  }
  store::Store& store() { return *store_; }
  const store::WriteTileResult& last() const { return last_; }

 private:
  std::string path_;
  std::unique_ptr<store::Store> store_;
  int surveys_ = 0;
  store::WriteTileResult last_;
};

// The frame's view of map intersection x: map = R frame + t, so frame =
// R^-1 (map - t); azimuths turn by -theta.
GroundIntersection Seen(const MapX& x,
                        double theta_deg,
                        const Eigen::Vector2d& t,
                        const Eigen::Vector2d& noise = Eigen::Vector2d::Zero()) {
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(theta_deg * kDeg).toRotationMatrix();
  GroundIntersection g;
  g.position_ne_m = r.transpose() * (x.ne - t) + noise;
  for (double a : x.azimuths_deg)
    g.branch_azimuths_deg.push_back(std::fmod(a - theta_deg + 720.0, 360.0));
  std::sort(g.branch_azimuths_deg.begin(), g.branch_azimuths_deg.end());
  const size_t n = g.branch_azimuths_deg.size();
  for (size_t k = 0; k < n; ++k) {
    const double next = k + 1 < n ? g.branch_azimuths_deg[k + 1] : g.branch_azimuths_deg[0] + 360;
    g.angle_gaps_deg.push_back(next - g.branch_azimuths_deg[k]);
    g.branch_widths_m.push_back(8.0);
  }
  return g;
}

GroundRoad SeenRoad(const std::vector<Eigen::Vector2d>& line,
                    double theta_deg,
                    const Eigen::Vector2d& t,
                    int from = -1,
                    int to = -1) {
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(theta_deg * kDeg).toRotationMatrix();
  GroundRoad g;
  for (const auto& p : line) g.centreline_ne_m.push_back(r.transpose() * (p - t));
  for (size_t k = 1; k < line.size(); ++k) g.length_m += (line[k] - line[k - 1]).norm();
  g.width_m = 8.0;
  g.from_intersection = from;
  g.to_intersection = to;
  return g;
}

// Densely sampled segment a -> b.
std::vector<Eigen::Vector2d> Line(const Eigen::Vector2d& a,
                                  const Eigen::Vector2d& b,
                                  double step = 2.0) {
  std::vector<Eigen::Vector2d> out;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  for (int k = 0; k <= n; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / n));
  return out;
}

// A few intersections of varied shapes over a 300 m frame.
std::vector<MapX> Town() {
  return {{{0, 0}, {0, 90, 180, 270}},
          {{110, 5}, {3, 93, 185}},
          {{-95, 40}, {10, 100, 190, 280}},
          {{30, -120}, {45, 135, 300}},
          {{-60, -80}, {20, 150, 260}},
          {{80, 130}, {0, 120, 240}}};
}

Eigen::Matrix2d Cov(double sigma_m) { return Eigen::Matrix2d::Identity() * sigma_m * sigma_m; }

TEST(Matcher, UmeyamaRecoversAKnownRotationAndTranslation) {
  MapStore ms;
  const store::Store& s = ms.Write(Town());
  for (const auto& [theta, t] : std::vector<std::pair<double, Eigen::Vector2d>>{
           {0.0, {3.0, -4.0}}, {1.0, {-2.0, 3.0}}, {-1.0, {0.5, 0.25}}}) {
    Matcher matcher(s, Ned(), MatcherOptions{});
    GroundFeatures f;
    f.camera_ground_ne_m = {20.0, 10.0};  // as predicted
    for (const MapX& x : Town()) f.intersections.push_back(Seen(x, theta, t));
    const MatchResult r = matcher.Match(f, f.camera_ground_ne_m, Cov(5.0));
    ASSERT_EQ(r.status, MatchStatus::kFix) << r.reason;
    EXPECT_EQ(r.thread, MatchThread::kPattern);
    EXPECT_EQ(r.matched, 6);
    EXPECT_EQ(r.detected, 6);
    const Eigen::Matrix2d rot = Eigen::Rotation2Dd(theta * kDeg).toRotationMatrix();
    const Eigen::Vector2d truth = rot * f.camera_ground_ne_m + t;
    EXPECT_LT((r.fix.position_ne_m - truth).norm(), 1e-3) << theta;
    ASSERT_TRUE(r.fix.has_heading);
    EXPECT_NEAR(r.fix.heading_correction_deg, theta, 1e-4);
    EXPECT_EQ(r.fix.dof, 2);
    // Noise-free: the covariance is the floor model's (1 m per point, 6 points).
    EXPECT_GT(r.fix.covariance_ne_m2.trace(), 2.0 * (1.0 + 2.0 / 6) / 6 - 1e-9);
    EXPECT_LT(r.fix.covariance_ne_m2.trace(), 2.0);
  }
}

TEST(Matcher, ACorrectMatchWithinTheGatesOnNoisyDetections) {
  MapStore ms;
  const store::Store& s = ms.Write(Town());
  Matcher matcher(s, Ned(), MatcherOptions{});
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.5);
  const Eigen::Vector2d t(2.0, -3.0);
  GroundFeatures f;
  f.camera_ground_ne_m = {0.0, 0.0};
  for (const MapX& x : Town()) f.intersections.push_back(Seen(x, 0.5, t, {noise(rng), noise(rng)}));
  const MatchResult r = matcher.Match(f, {0.0, 0.0}, Cov(4.0));
  ASSERT_EQ(r.status, MatchStatus::kFix) << r.reason;
  EXPECT_EQ(r.matched, 6);
  EXPECT_LT((r.fix.position_ne_m - t).norm(), 0.8);
  EXPECT_NEAR(r.fix.heading_correction_deg, 0.5, 0.5);
  // The stated covariance holds the error at 3 sigma.
  const Eigen::Vector2d e = r.fix.position_ne_m - t;
  EXPECT_LT(e.dot(r.fix.covariance_ne_m2.inverse() * e), 9.0);
  for (const MatchedPair& p : r.pairs) EXPECT_GT(p.map_id, 0);
  // Outside the 8 m gate (10.4 m): nothing.
  GroundFeatures far = f;
  for (auto& g : far.intersections) g.position_ne_m += Eigen::Vector2d(12.0, 0.0);
  EXPECT_EQ(matcher.Match(far, {0.0, 0.0}, Cov(20.0)).status, MatchStatus::kNoCandidates);
  // Inside 8 m (5 m) but outside 3 sigma (3.4 m) of a confident filter: nothing.
  GroundFeatures off = f;
  for (auto& g : off.intersections) g.position_ne_m += Eigen::Vector2d(6.0, 0.0);
  EXPECT_EQ(matcher.Match(off, {0.0, 0.0}, Cov(0.5)).status, MatchStatus::kNoCandidates);
  // Azimuths 3 deg off (mean), the paper's gate alone: nothing.
  GroundFeatures turned = f;
  for (auto& g : turned.intersections)
    for (double& a : g.branch_azimuths_deg) a = std::fmod(a + 3.5, 360.0);
  MatcherOptions paper;
  paper.adaptive_angle_gate = false;
  Matcher fixed_gate(s, Ned(), paper);
  EXPECT_EQ(fixed_gate.Match(turned, {0.0, 0.0}, Cov(4.0)).status, MatchStatus::kNoCandidates);
}

// Each frame intersection's branches turned by +d, -d, +d, ... (about zero
// mean), or all by `common` (a heading error).
GroundFeatures TurnedBranches(GroundFeatures f, double d, double common = 0.0) {
  for (auto& g : f.intersections) {
    for (size_t k = 0; k < g.branch_azimuths_deg.size(); ++k) {
      const double turn = common + (k % 2 == 0 ? d : -d);
      g.branch_azimuths_deg[k] = std::fmod(g.branch_azimuths_deg[k] + turn + 360.0, 360.0);
    }
    std::sort(g.branch_azimuths_deg.begin(), g.branch_azimuths_deg.end());
  }
  return f;
}

TEST(Matcher, TheAngleGateFollowsTheDescriptorUncertaintyAndTheHeadingSigma) {
  MapStore ms;
  const store::Store& s = ms.Write(Town());
  const Eigen::Vector2d t(2.0, -1.0);
  GroundFeatures f;
  f.gsd_m = 0.25;  // frames at 0.25 m against a store of 0.45 m imagery (Joplin's)
  for (const MapX& x : Town()) f.intersections.push_back(Seen(x, 0.0, t));
  MatcherOptions adaptive;
  adaptive.adaptive_angle_gate = true;
  adaptive.store_gsd_m = 0.45;
  MatcherOptions paper = adaptive;
  paper.adaptive_angle_gate = false;
  // Branches 4 deg off each (mean 4 > 2 deg): the paper's gate finds no
  // candidate; within the two extractions' uncertainty (1.35 and 2.43 deg a
  // branch) the adaptive one does, and the pattern fixes.
  const GroundFeatures four = TurnedBranches(f, 4.0);
  EXPECT_EQ(Matcher(s, Ned(), paper).Match(four, {0, 0}, Cov(4.0)).status,
            MatchStatus::kNoCandidates);
  const MatchResult r = Matcher(s, Ned(), adaptive).Match(four, {0, 0}, Cov(4.0));
  ASSERT_EQ(r.status, MatchStatus::kFix) << r.reason;
  EXPECT_EQ(r.matched, 6);
  EXPECT_LT((r.fix.position_ne_m - t).norm(), 1e-3);
  // 12 deg a branch is beyond it.
  EXPECT_EQ(Matcher(s, Ned(), adaptive).Match(TurnedBranches(f, 12.0), {0, 0}, Cov(4.0)).status,
            MatchStatus::kNoCandidates);
  // The uncertainty scales with the GSD: at 0.05 m on both sides 4 deg is
  // too much (the paper's 2 deg floor is then the gate).
  MatcherOptions fine = adaptive;
  fine.store_gsd_m = 0.05;
  GroundFeatures fine_four = four;
  fine_four.gsd_m = 0.05;
  EXPECT_EQ(Matcher(s, Ned(), fine).Match(fine_four, {0, 0}, Cov(4.0)).status,
            MatchStatus::kNoCandidates);
  // All branches 7 deg off (the predicted heading's error): rejected by a
  // filter sure of its heading, a candidate for one with a 4 deg sigma.
  const GroundFeatures rotated = TurnedBranches(f, 0.0, 7.0);
  EXPECT_EQ(Matcher(s, Ned(), adaptive).Match(rotated, {0, 0}, Cov(4.0), 0.0).status,
            MatchStatus::kNoCandidates);
  const MatchResult h = Matcher(s, Ned(), adaptive).Match(rotated, {0, 0}, Cov(4.0), 4.0);
  ASSERT_EQ(h.status, MatchStatus::kFix) << h.reason;
  EXPECT_EQ(h.matched, 6);
}

TEST(Matcher, OneLineageIsOneCandidate) {
  // Two surveys of the same town, the second 4 m off (more than the pattern
  // tolerance) and continuing the first's lineages: the newest is the map,
  // once, not two places to be ambiguous about.
  MapStore ms;
  ms.Write(Town());
  const std::vector<store::IntersectionId> first = ms.last().intersection_ids;
  std::vector<MapX> moved = Town();
  for (MapX& x : moved) x.ne += Eigen::Vector2d(4.0, 0.0);
  const store::Store& s = ms.Write(moved);
  std::vector<store::LineageUpdate> updates;
  for (size_t k = 0; k < first.size(); ++k)
    updates.push_back({ms.last().intersection_ids[k], first[k], 2});
  ms.store().UpdateIntersectionLineages(updates);
  MatcherOptions o;
  Matcher matcher(s, Ned(), o);
  GroundFeatures f;
  for (const MapX& x : moved) f.intersections.push_back(Seen(x, 0.0, {2.0, 0.0}));
  const MatchResult r = matcher.Match(f, {0.0, 0.0}, Cov(5.0));
  ASSERT_EQ(r.status, MatchStatus::kFix) << r.reason;
  EXPECT_EQ(matcher.cached_intersections(), 6);
  EXPECT_LT((r.fix.position_ne_m - Eigen::Vector2d(2.0, 0.0)).norm(), 1e-3);
}

TEST(Matcher, APermutedPatternIsRejected) {
  // Four intersections with distinct shapes; the map holds the same shapes at
  // permuted places. With gates wide enough to reach them, each frame
  // intersection has its shape's candidate, but the polygons disagree.
  const std::vector<MapX> map = {{{0, 0}, {0, 90, 180, 270}},
                                 {{60, 10}, {0, 120, 240}},
                                 {{20, 70}, {30, 150, 270}},
                                 {{-50, 30}, {10, 100, 200}}};
  std::vector<MapX> permuted = map;
  const int order[4] = {2, 0, 3, 1};
  for (int k = 0; k < 4; ++k) permuted[k].ne = map[order[k]].ne;
  MapStore ms;
  const store::Store& s = ms.Write(permuted);
  // The paper's gate, and the adaptive one with an unsure heading (5 deg).
  for (const bool adaptive : {false, true}) {
    MatcherOptions o;
    o.max_distance_m = 200.0;
    o.adaptive_angle_gate = adaptive;
    Matcher matcher(s, Ned(), o);
    GroundFeatures f;
    f.gsd_m = 0.5;
    for (const MapX& x : map) f.intersections.push_back(Seen(x, 0.0, {0, 0}));
    const MatchResult r = matcher.Match(f, {0.0, 0.0}, Cov(50.0), adaptive ? 5.0 : 0.0);
    EXPECT_NE(r.status, MatchStatus::kFix) << adaptive;
    EXPECT_EQ(r.thread, MatchThread::kPattern);
    std::printf("permuted: %s (%s)\n", ToString(r.status), r.reason.c_str());
  }
}

TEST(Matcher, AMirroredPatternIsRejected) {
  // X junctions (symmetric under the mirror) at the corners of a scalene
  // quadrilateral; the map holds its mirror image about the north axis.
  const std::vector<Eigen::Vector2d> pts = {{0, 0}, {50, 15}, {35, 80}, {-30, 45}};
  MapStore ms;
  std::vector<MapX> mirrored;
  for (const auto& p : pts) mirrored.push_back({{p.x(), 20.0 - p.y()}, {0, 90, 180, 270}});
  const store::Store& s = ms.Write(mirrored);
  MatcherOptions o;
  o.max_distance_m = 200.0;
  GroundFeatures f;
  for (const auto& p : pts) f.intersections.push_back(Seen({p, {0, 90, 180, 270}}, 0.0, {0, 0}));
  for (const bool adaptive : {false, true}) {
    o.adaptive_angle_gate = adaptive;
    Matcher matcher(s, Ned(), o);
    const MatchResult r = matcher.Match(f, {0.0, 0.0}, Cov(50.0), adaptive ? 5.0 : 0.0);
    EXPECT_NE(r.status, MatchStatus::kFix) << adaptive;
    std::printf("mirrored: %s (%s)\n", ToString(r.status), r.reason.c_str());
  }
  o.adaptive_angle_gate = false;
  // The control: the unmirrored map is matched.
  MapStore ms2;
  std::vector<MapX> same;
  for (const auto& p : pts) same.push_back({p + Eigen::Vector2d(3, 3), {0, 90, 180, 270}});
  Matcher control(ms2.Write(same), Ned(), o);
  EXPECT_EQ(control.Match(f, {0.0, 0.0}, Cov(50.0)).status, MatchStatus::kFix);
}

// Identical X junctions every 40 m, and a frame seeing a 2x2 block of them
// (shifted by (2, 1) m).
std::vector<MapX> XGrid() {
  std::vector<MapX> grid;
  for (int i = -5; i <= 5; ++i)
    for (int j = -5; j <= 5; ++j) grid.push_back({{40.0 * i, 40.0 * j}, {0, 90, 180, 270}});
  return grid;
}

GroundFeatures GridBlock() {
  GroundFeatures f;
  for (const auto& p : {Eigen::Vector2d(0, 0),
                        Eigen::Vector2d(40, 0),
                        Eigen::Vector2d(0, 40),
                        Eigen::Vector2d(40, 40)})
    f.intersections.push_back(Seen({p, {0, 90, 180, 270}}, 0.0, {2.0, 1.0}));
  return f;
}

TEST(Matcher, ARepeatedGridWithinTheSearchRegionIsAmbiguous) {
  // Identical X junctions every 40 m; the frame sees a 2x2 block of them.
  MapStore ms;
  const store::Store& s = ms.Write(XGrid());
  GroundFeatures f = GridBlock();
  // A filter unsure by 30 m, gates opened to 100 m: the block fits at 9
  // places (each one grid step away): ambiguous, no fix.
  MatcherOptions wide;
  wide.max_distance_m = 100.0;
  Matcher m1(s, Ned(), wide);
  const MatchResult r = m1.Match(f, {0.0, 0.0}, Cov(30.0));
  EXPECT_EQ(r.status, MatchStatus::kAmbiguous) << r.reason;
  EXPECT_FALSE(r.reason.empty());
  // So with the adaptive angle gate and an unsure heading.
  wide.adaptive_angle_gate = true;
  Matcher m3(s, Ned(), wide);
  EXPECT_EQ(m3.Match(f, {0.0, 0.0}, Cov(30.0), 5.0).status, MatchStatus::kAmbiguous);
  // A confident filter and the paper's gates: the one place.
  Matcher m2(s, Ned(), MatcherOptions{});
  const MatchResult ok = m2.Match(f, {0.0, 0.0}, Cov(3.0));
  ASSERT_EQ(ok.status, MatchStatus::kFix) << ok.reason;
  EXPECT_LT((ok.fix.position_ne_m - Eigen::Vector2d(2.0, 1.0)).norm(), 1e-3);
}

// The frame's intersections as another year's extraction repeats them: the
// positions, but branch azimuths 8 deg off each (alternating signs) and the
// first intersection (an X) seen as a T.
GroundFeatures LooselyRepeated(const std::vector<MapX>& map, const Eigen::Vector2d& t) {
  GroundFeatures f;
  f.gsd_m = 0.45;
  for (const MapX& x : map) f.intersections.push_back(Seen(x, 0.5, t));
  f = TurnedBranches(f, 8.0);
  GroundIntersection& x = f.intersections[0];
  x.branch_azimuths_deg.pop_back();
  x.angle_gaps_deg.pop_back();
  x.branch_widths_m.pop_back();
  return f;
}

TEST(Matcher, ThreeIntersectionsAgreeingOnOneTransformOutweighTheirDescriptors) {
  MapStore ms;
  const store::Store& s = ms.Write(Town());
  const Eigen::Vector2d t(2.0, -3.0);
  const GroundFeatures f = LooselyRepeated(Town(), t);
  // The descriptor gates (paper and adaptive) leave nothing.
  for (const bool adaptive : {false, true}) {
    MatcherOptions o;
    o.adaptive_angle_gate = adaptive;
    Matcher m(s, Ned(), o);
    const MatchResult r = m.Match(f, {0.0, 0.0}, Cov(4.0), 1.0);
    EXPECT_EQ(r.status, MatchStatus::kNoCandidates) << adaptive << " " << r.reason;
  }
  MatcherOptions o;
  o.consensus_candidates = true;
  Matcher m(s, Ned(), o);
  const MatchResult r = m.Match(f, {0.0, 0.0}, Cov(4.0), 1.0);
  ASSERT_EQ(r.status, MatchStatus::kFix) << r.reason;
  EXPECT_EQ(r.thread, MatchThread::kPattern);
  EXPECT_EQ(r.matched, 6);
  EXPECT_LT((r.fix.position_ne_m - t).norm(), 0.1);
  EXPECT_FALSE(r.fix.has_heading);  // loose positions: no heading measured
  // Two loose pairs are no consensus.
  GroundFeatures two = f;
  two.intersections.resize(2);
  EXPECT_NE(m.Match(two, {0.0, 0.0}, Cov(4.0), 1.0).status, MatchStatus::kFix);
  // Three are, unless consensus_min_pairs asks for more.
  GroundFeatures three = f;
  three.intersections.resize(3);
  EXPECT_EQ(m.Match(three, {0.0, 0.0}, Cov(4.0), 1.0).status, MatchStatus::kFix);
  MatcherOptions four = o;
  four.consensus_min_pairs = 4;
  Matcher m4(s, Ned(), four);
  EXPECT_NE(m4.Match(three, {0.0, 0.0}, Cov(4.0), 1.0).status, MatchStatus::kFix);
  // Branches 20 deg off are beyond consensus_angle_deg (15).
  const GroundFeatures far_off = TurnedBranches(f, 12.0);
  EXPECT_NE(m.Match(far_off, {0.0, 0.0}, Cov(4.0), 1.0).status, MatchStatus::kFix);
  // Outside the position gate: nothing, as without the option.
  GroundFeatures shifted = f;
  for (auto& g : shifted.intersections) g.position_ne_m += Eigen::Vector2d(12.0, 0.0);
  EXPECT_EQ(m.Match(shifted, {0.0, 0.0}, Cov(20.0), 1.0).status, MatchStatus::kNoCandidates);
}

TEST(Matcher, ConsensusCandidatesKeepThePolygonAndAmbiguityRules) {
  MatcherOptions o;
  o.consensus_candidates = true;
  // A 2x2 block of a grid of identical X junctions every 40 m, branches 8
  // deg off: within a 100 m gate the block fits at 9 places.
  MapStore ms;
  const store::Store& s = ms.Write(XGrid());
  GroundFeatures f = GridBlock();
  f = TurnedBranches(f, 8.0);
  MatcherOptions wide = o;
  wide.max_distance_m = 100.0;
  Matcher m1(s, Ned(), wide);
  const MatchResult r = m1.Match(f, {0.0, 0.0}, Cov(30.0));
  EXPECT_EQ(r.status, MatchStatus::kAmbiguous) << r.reason;
  // A confident filter: the one place.
  Matcher m2(s, Ned(), o);
  const MatchResult ok = m2.Match(f, {0.0, 0.0}, Cov(3.0));
  ASSERT_EQ(ok.status, MatchStatus::kFix) << ok.reason;
  EXPECT_LT((ok.fix.position_ne_m - Eigen::Vector2d(2.0, 1.0)).norm(), 1e-3);
  // A mirrored scalene quadrilateral of X junctions, branches 8 deg off, so
  // every pair is a loose one: no fix.
  const std::vector<Eigen::Vector2d> pts = {{0, 0}, {50, 15}, {35, 80}, {-30, 45}};
  std::vector<MapX> mirrored;
  for (const auto& p : pts) mirrored.push_back({{p.x(), 20.0 - p.y()}, {0, 90, 180, 270}});
  MapStore ms2;
  wide.max_distance_m = 200.0;
  Matcher m3(ms2.Write(mirrored), Ned(), wide);
  GroundFeatures g;
  for (const auto& p : pts) g.intersections.push_back(Seen({p, {0, 90, 180, 270}}, 0.0, {0, 0}));
  g = TurnedBranches(g, 8.0);
  const MatchResult mr = m3.Match(g, {0.0, 0.0}, Cov(50.0));
  EXPECT_NE(mr.status, MatchStatus::kFix) << mr.reason;
  // Three detections, two of them 20 m apart and off by 0.8 m across their
  // side: the pair's own fit misses the third by 4.8 m, so it is kept as an
  // association of its own whose camera point (150 m away) differs; it is a
  // subset of the best one, the same match, not a rival.
  const std::vector<MapX> tri = {
      {{0, 0}, {0, 90, 180, 270}}, {{20, 0}, {0, 90, 270}}, {{0, 60}, {0, 90, 180}}};
  MapStore ms4;
  Matcher m5(ms4.Write(tri), Ned(), o);
  GroundFeatures h;
  for (const MapX& x : tri) h.intersections.push_back(Seen(x, 0.0, {0, 0}));
  h = TurnedBranches(h, 8.0);
  h.intersections[0].position_ne_m += Eigen::Vector2d(0.0, 0.8);
  h.intersections[1].position_ne_m += Eigen::Vector2d(0.0, -0.8);
  h.camera_ground_ne_m = {-150.0, 0.0};
  const MatchResult sub = m5.Match(h, {0.0, 0.0}, Cov(4.0));
  ASSERT_EQ(sub.status, MatchStatus::kFix) << sub.reason;
  EXPECT_EQ(sub.matched, 3);
  // A map 5 km away: nothing.
  std::vector<MapX> elsewhere = Town();
  for (MapX& x : elsewhere) x.ne += Eigen::Vector2d(5000.0, 0.0);
  MapStore ms3;
  Matcher m4(ms3.Write(elsewhere), Ned(), o);
  EXPECT_EQ(m4.Match(LooselyRepeated(Town(), {1.0, 1.0}), {0.0, 0.0}, Cov(5.0), 1.0).status,
            MatchStatus::kNoCandidates);
}

TEST(Matcher, AStraightRoadConstrainsOnlyAcrossTrack) {
  // A road due north-east; the frame sees 200 m of it 3 m to the side and
  // 20 m along it.
  const Eigen::Vector2d dir = Eigen::Vector2d(1, 1).normalized(), normal(-dir.y(), dir.x());
  MapStore ms;
  const store::Store& s = ms.Write({}, {Line(-400 * dir, 400 * dir)});
  MatcherOptions one_section;  // one road: no second section to agree
  one_section.spline_min_sections = 1;
  Matcher matcher(s, Ned(), one_section);
  GroundFeatures f;
  const Eigen::Vector2d t = 3.0 * normal + 20.0 * dir;  // map = frame + t
  f.roads.push_back(SeenRoad(Line(-100 * dir, 100 * dir), 0.0, t));
  f.camera_ground_ne_m = {0.0, 0.0};
  const MatchResult r = matcher.Match(f, {0.0, 0.0}, Cov(3.0));
  ASSERT_EQ(r.status, MatchStatus::kFix) << r.reason;
  EXPECT_EQ(r.thread, MatchThread::kSpline);
  EXPECT_EQ(r.fix.dof, 1);
  EXPECT_NEAR(std::abs(r.fix.constrained_direction_ne.dot(normal)), 1.0, 1e-3);
  EXPECT_NEAR(r.fix.position_ne_m.dot(r.fix.constrained_direction_ne),
              t.dot(r.fix.constrained_direction_ne),
              0.2);
  EXPECT_GT(r.fix.variance_m2, 0.0);
  EXPECT_FALSE(r.fix.has_heading);
}

TEST(Matcher, ACurvedRoadGivesATwoDofFix) {
  // A quarter circle of 60 m radius joined to straights.
  std::vector<Eigen::Vector2d> curve = Line({-150, -60}, {0, -60});
  for (int k = 1; k <= 45; ++k) {
    const double a = k * 2.0 * kDeg;
    curve.push_back({60.0 * std::sin(a), -60.0 * std::cos(a)});
  }
  for (const auto& p : Line({60, 0}, {60, 150})) curve.push_back(p);
  MapStore ms;
  const std::vector<Eigen::Vector2d> other = Line({-150, 40}, {20, 200});
  const store::Store& s = ms.Write({}, {curve, other});
  MatcherOptions one_section;
  one_section.spline_min_sections = 1;
  Matcher matcher(s, Ned(), one_section);
  const Eigen::Vector2d t(2.5, -1.5);
  GroundFeatures f;
  f.roads.push_back(SeenRoad(curve, 0.0, t));
  const MatchResult r = matcher.Match(f, {0.0, 0.0}, Cov(3.0));
  ASSERT_EQ(r.status, MatchStatus::kFix) << r.reason;
  EXPECT_EQ(r.thread, MatchThread::kSpline);
  EXPECT_EQ(r.fix.dof, 2);
  EXPECT_LT((r.fix.position_ne_m - t).norm(), 0.3);

  // By default a second road's section must agree: the curve alone is no
  // fix; with the other road seen at the same offset it is (both matched);
  // with the other road 6 m off across itself it is not.
  Matcher two(s, Ned(), MatcherOptions{});
  const MatchResult alone = two.Match(f, {0.0, 0.0}, Cov(3.0));
  EXPECT_EQ(alone.status, MatchStatus::kInconsistent);
  EXPECT_NE(alone.reason.find("second road section"), std::string::npos) << alone.reason;
  GroundFeatures both = f;
  both.roads.push_back(SeenRoad(other, 0.0, t));
  const MatchResult agreed = two.Match(both, {0.0, 0.0}, Cov(3.0));
  ASSERT_EQ(agreed.status, MatchStatus::kFix) << agreed.reason;
  EXPECT_EQ(agreed.fix.dof, 2);
  EXPECT_EQ(agreed.matched, 2);
  EXPECT_LT((agreed.fix.position_ne_m - t).norm(), 0.3);
  const Eigen::Vector2d dir = (other.back() - other.front()).normalized();
  GroundFeatures apart = f;
  apart.roads.push_back(SeenRoad(other, 0.0, t + 6.0 * Eigen::Vector2d(-dir.y(), dir.x())));
  const MatchResult disagreed = two.Match(apart, {0.0, 0.0}, Cov(3.0));
  EXPECT_NE(disagreed.status, MatchStatus::kFix);
}

TEST(Matcher, TwoCrossingStraightRoadsGiveATwoDofFix) {
  // A north-south road and an east-west one 200 m north; the frame sees 200 m
  // of each, no intersection.
  const std::vector<Eigen::Vector2d> a = Line({-400, 0}, {400, 0});
  const std::vector<Eigen::Vector2d> b = Line({200, -400}, {200, 400});
  const std::vector<Eigen::Vector2d> c = Line({-400, 150}, {400, 150});  // parallel to a
  MapStore ms;
  const store::Store& s = ms.Write({}, {a, b, c});
  Matcher matcher(s, Ned(), MatcherOptions{});
  const Eigen::Vector2d t(2.5, -1.5);  // map = frame + t
  GroundFeatures f;
  f.roads.push_back(SeenRoad(Line({-100, 0}, {100, 0}), 0.0, t));
  f.roads.push_back(SeenRoad(Line({200, -100}, {200, 100}), 0.0, t));
  const MatchResult r = matcher.Match(f, {0.0, 0.0}, Cov(3.0));
  ASSERT_EQ(r.status, MatchStatus::kFix) << r.reason;
  EXPECT_EQ(r.thread, MatchThread::kSpline);
  EXPECT_EQ(r.fix.dof, 2);
  EXPECT_EQ(r.matched, 2);
  EXPECT_LT((r.fix.position_ne_m - t).norm(), 0.3);
  // Both directions constrained: the covariance is finite and positive.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(r.fix.covariance_ne_m2);
  EXPECT_GT(eig.eigenvalues()(0), 0.0);
  EXPECT_LT(eig.eigenvalues()(1), 2.0);
  const Eigen::Vector2d e = r.fix.position_ne_m - t;
  EXPECT_LT(e.dot(r.fix.covariance_ne_m2.inverse() * e), 9.21);
  // A third road (parallel to the first) seen 5 m off across itself
  // disagrees: no 2-dof fix from the crossing pair.
  GroundFeatures g = f;
  g.roads.push_back(SeenRoad(Line({-100, 150}, {100, 150}), 0.0, t + Eigen::Vector2d(0.0, 5.0)));
  const MatchResult d = matcher.Match(g, {0.0, 0.0}, Cov(3.0));
  EXPECT_FALSE(d.status == MatchStatus::kFix && d.fix.dof == 2) << ToString(d.status);
}

TEST(Matcher, OneIntersectionIsConfirmedByItsRoads) {
  const MapX x{{10, 20}, {0, 90, 270}};
  const std::vector<std::vector<Eigen::Vector2d>> roads = {
      Line({10, 20}, {150, 20}), Line({10, 20}, {10, 160}), Line({10, 20}, {10, -120})};
  MapStore ms;
  const store::Store& s = ms.Write({x}, roads);
  Matcher matcher(s, Ned(), MatcherOptions{});
  const Eigen::Vector2d t(-2.0, 3.0);
  GroundFeatures f;
  f.intersections.push_back(Seen(x, 0.0, t));
  for (const auto& r : roads) f.roads.push_back(SeenRoad(r, 0.0, t, 0, -1));
  const MatchResult r = matcher.Match(f, {0.0, 0.0}, Cov(3.0));
  ASSERT_EQ(r.status, MatchStatus::kFix) << r.reason;
  EXPECT_EQ(r.thread, MatchThread::kIntersectionSpline);
  EXPECT_LT((r.fix.position_ne_m - t).norm(), 1e-3);
  EXPECT_EQ(r.matched, 4);
  // The translation alone; the filter's heading error enters through the
  // lever to the camera point, the azimuths' heading is a loose measurement.
  EXPECT_TRUE(r.fix.has_heading);
  EXPECT_GE(r.fix.heading_sigma_deg, 2.0 / std::sqrt(3.0) - 1e-9);
  EXPECT_LT(
      (r.fix.heading_lever_ne_m - (f.intersections[0].position_ne_m - f.camera_ground_ne_m)).norm(),
      1e-9);
  // Roads that do not lie on the map's (turned 10 degrees about the
  // intersection): not confirmed, and no spline fits either.
  GroundFeatures bent = f;
  const Eigen::Vector2d c = bent.intersections[0].position_ne_m;
  const Eigen::Matrix2d turn = Eigen::Rotation2Dd(10.0 * kDeg).toRotationMatrix();
  for (auto& road : bent.roads)
    for (auto& p : road.centreline_ne_m) p = c + turn * (p - c);
  const MatchResult b = matcher.Match(bent, {0.0, 0.0}, Cov(3.0));
  EXPECT_NE(b.status, MatchStatus::kFix) << ToString(b.thread) << " " << b.fix.dof;
  // A filter unsure by 15 m (the gate raised to 60 m, as replay does for
  // its start): with one_intersection_max_gate_m 20 the 45 m gate is too
  // wide for one intersection; a confident filter still gets its fix.
  MatcherOptions narrow;
  narrow.max_distance_m = 60.0;
  Matcher wide_gate(s, Ned(), narrow);
  EXPECT_EQ(wide_gate.Match(f, {0.0, 0.0}, Cov(15.0)).thread, MatchThread::kIntersectionSpline);
  narrow.one_intersection_max_gate_m = 20.0;
  Matcher limited(s, Ned(), narrow);
  const MatchResult w = limited.Match(f, {0.0, 0.0}, Cov(15.0));
  EXPECT_NE(w.thread, MatchThread::kIntersectionSpline) << w.reason;
  EXPECT_EQ(limited.Match(f, {0.0, 0.0}, Cov(3.0)).thread, MatchThread::kIntersectionSpline);
}

TEST(Matcher, AFrameOverAnotherAreaGivesNoFix) {
  // The map is 5 km away.
  std::vector<MapX> elsewhere = Town();
  std::vector<std::vector<Eigen::Vector2d>> roads;
  for (MapX& x : elsewhere) {
    x.ne += Eigen::Vector2d(5000.0, 0.0);
    roads.push_back(Line(x.ne, x.ne + Eigen::Vector2d(0, 100)));
  }
  MapStore ms;
  const store::Store& s = ms.Write(elsewhere, roads);
  MatcherOptions o;
  o.adaptive_angle_gate = true;  // the gate changes nothing 5 km away
  Matcher matcher(s, Ned(), o);
  GroundFeatures f;
  for (const MapX& x : Town()) f.intersections.push_back(Seen(x, 0.0, {1.0, 1.0}));
  f.roads.push_back(SeenRoad(Line({0, 0}, {0, 100}), 0.0, {0, 0}));
  const MatchResult r = matcher.Match(f, {0.0, 0.0}, Cov(5.0), 3.0);
  EXPECT_EQ(r.status, MatchStatus::kNoCandidates) << ToString(r.status) << " " << r.reason;
  EXPECT_EQ(matcher.cached_intersections(), 0);
  EXPECT_EQ(r.matched, 0);
  EXPECT_EQ(r.detected, 7);
  EXPECT_EQ(matcher.Match(GroundFeatures{}, {0.0, 0.0}, Cov(5.0)).status, MatchStatus::kNoFeatures);
}

TEST(Matcher, TheRegionCacheQueriesOnlyWhenTheRegionMovesOut) {
  MapStore ms;
  const store::Store& s = ms.Write(Town());
  MatcherOptions o;
  o.cache_margin_m = 100.0;
  o.max_distance_m = 1000.0;  // the covariance bounds the gate
  Matcher matcher(s, Ned(), o);
  GroundFeatures f;
  for (const MapX& x : Town()) f.intersections.push_back(Seen(x, 0.0, {1.0, 1.0}));
  EXPECT_EQ(matcher.region_queries(), 0);
  EXPECT_EQ(matcher.Match(f, {0.0, 0.0}, Cov(3.0)).status, MatchStatus::kFix);
  EXPECT_EQ(matcher.region_queries(), 1);
  EXPECT_EQ(matcher.cached_intersections(), 6);
  // Small moves of the prediction stay inside the margin.
  for (double d : {10.0, 30.0, 60.0, 90.0}) {
    GroundFeatures g = f;
    for (auto& x : g.intersections) x.position_ne_m += Eigen::Vector2d(d, 0.0);
    matcher.Match(g, {d, 0.0}, Cov(3.0));
  }
  EXPECT_EQ(matcher.region_queries(), 1);
  // Out of the cached region: one refresh.
  for (auto& x : f.intersections) x.position_ne_m += Eigen::Vector2d(150.0, 0.0);
  matcher.Match(f, {150.0, 0.0}, Cov(3.0));
  EXPECT_EQ(matcher.region_queries(), 2);
  // A covariance grown past the margin also refreshes.
  matcher.Match(f, {150.0, 0.0}, Cov(300.0));
  EXPECT_EQ(matcher.region_queries(), 3);
}

TEST(Matcher, RejectsBadOptions) {
  MapStore ms;
  const store::Store& s = ms.Write(Town());
  MatcherOptions o;
  o.max_angle_deg = 0.0;
  EXPECT_THROW(Matcher(s, Ned(), o), OptionError);
  o = MatcherOptions{};
  o.search_sigma = -1.0;
  EXPECT_THROW(Matcher(s, Ned(), o), OptionError);
  o = MatcherOptions{};
  o.consensus_min_pairs = 2;
  EXPECT_THROW(Matcher(s, Ned(), o), OptionError);
  o = MatcherOptions{};
  o.consensus_angle_deg = 0.0;
  EXPECT_THROW(Matcher(s, Ned(), o), OptionError);
  EXPECT_STREQ(ToString(MatchStatus::kAmbiguous), "ambiguous");
  EXPECT_STREQ(ToString(MatchThread::kIntersectionSpline), "intersection_spline");
}

}  // namespace
}  // namespace survey::nav

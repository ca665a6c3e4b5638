// The diff's rules on hand-made surveys (the synthetic scenes remove, build
// and re-route whole streets): a T that gains a branch, a street re-routed
// around a block, a street under a nodata hole, and a junction whose lost
// branch still shows road pixels (not extracted, so no change).
#include <gtest/gtest.h>

#include <cmath>

#include "survey/diff/diff.h"
#include "survey/eval/geometry.h"

namespace survey::diff {
namespace {

using eval::Vec2;

constexpr double kLon0 = -94.5, kLat0 = 37.08;

store::LonLat At(double east_m, double north_m) {
  const double dlat = north_m / 111320.0;
  const double dlon = east_m / (111320.0 * std::cos(kLat0 * CV_PI / 180.0));
  return {kLon0 + dlon, kLat0 + dlat};
}

store::IntersectionRecord Junction(int64_t id, double e, double n, std::vector<double> az) {
  store::IntersectionRecord r;
  r.id = id;
  r.position = At(e, n);
  r.branch_azimuths_deg = az;
  r.angle_gaps_deg.assign(az.size(), 360.0 / az.size());
  r.branch_widths_m.assign(az.size(), 8.0);
  return r;
}

store::RoadRecord Road(int64_t id, const std::vector<Vec2>& points) {
  store::RoadRecord r;
  r.id = id;
  for (const Vec2& p : points) r.polyline.push_back(At(p.x(), p.y()));
  return r;
}

double DistanceToRoads(const Vec2& p, const std::vector<std::vector<Vec2>>& roads) {
  double best = 1e300;
  for (const auto& l : roads) {
    for (size_t k = 0; k + 1 < l.size(); ++k)
      best = std::min(best, eval::PointSegmentDistance(p, l[k], l[k + 1]));
  }
  return best;
}

// One tile of 8 m cells over [-200, 400] x [-200, 200] m: usable except in
// `hole` (x0, y0, x1, y1), road where a centreline passes within 5 m.
store::TileCoverage Coverage(const std::vector<std::vector<Vec2>>& roads,
                             const std::array<double, 4>& hole = {0, 0, 0, 0}) {
  store::TileCoverage c;
  c.cell_m = 8.0;
  c.cols = 75;
  c.rows = 50;
  const store::LonLat o = At(-196, 196), e = At(-188, 196), s = At(-196, 188);
  c.origin = o;
  c.col_dlon_deg = e.lon_deg - o.lon_deg;
  c.col_dlat_deg = e.lat_deg - o.lat_deg;
  c.row_dlon_deg = s.lon_deg - o.lon_deg;
  c.row_dlat_deg = s.lat_deg - o.lat_deg;
  const store::LonLat lo = At(-200, -200), hi = At(400, 200);
  c.box = {lo.lon_deg, lo.lat_deg, hi.lon_deg, hi.lat_deg};
  for (int r = 0; r < c.rows; ++r) {
    for (int k = 0; k < c.cols; ++k) {
      const Vec2 p(-196 + 8.0 * k, 196 - 8.0 * r);
      const bool in_hole =
          p.x() >= hole[0] && p.x() <= hole[2] && p.y() >= hole[1] && p.y() <= hole[3];
      c.usable_pct.push_back(in_hole ? 0 : 100);
      c.road_pct.push_back(!in_hole && DistanceToRoads(p, roads) <= 5.0 ? 100 : 0);
    }
  }
  return c;
}

const Change* Find(const DiffResult& r, bool road, int64_t from_id, int64_t to_id) {
  for (const Change& c : r.changes) {
    if (c.road == road && c.from_id == from_id && c.to_id == to_id) return &c;
  }
  return nullptr;
}

TEST(DiffRules, JunctionGainsABranchAndAStreetIsReRouted) {
  const std::vector<Vec2> main_street = {{-150, 0}, {150, 0}}, south = {{0, 0}, {0, -150}},
                          north = {{0, 0}, {0, 150}};
  const std::vector<Vec2> straight = {{300, -150}, {300, 150}};
  const std::vector<Vec2> detour = {
      {300, -150}, {300, -60}, {360, -30}, {360, 30}, {300, 60}, {300, 150}};
  SurveyData from, to;
  from.store_path = to.store_path = "s.gpkg";
  from.survey.name = "old";
  to.survey.name = "new";
  from.intersections = {Junction(1, 0, 0, {90, 180, 270})};
  to.intersections = {Junction(11, 0, 0, {0, 90, 180, 270})};
  from.roads = {Road(1, main_street), Road(2, south), Road(3, straight)};
  to.roads = {Road(11, main_street), Road(12, south), Road(13, north), Road(14, detour)};
  from.coverage = {Coverage({main_street, south, straight})};
  to.coverage = {Coverage({main_street, south, north, detour})};

  const DiffResult r = Diff(from, to, DiffOptions{});
  const Change* t = Find(r, false, 1, 11);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->kind, Kind::kChanged);
  EXPECT_EQ(t->change, "branch_added");
  EXPECT_EQ(Find(r, true, 1, 0)->kind, Kind::kUnchanged);
  EXPECT_EQ(Find(r, true, 2, 0)->kind, Kind::kUnchanged);
  EXPECT_EQ(Find(r, true, 0, 13)->kind, Kind::kAdded);
  const Change* old_road = Find(r, true, 3, 0);
  const Change* new_road = Find(r, true, 0, 14);
  ASSERT_NE(old_road, nullptr);
  ASSERT_NE(new_road, nullptr);
  EXPECT_EQ(old_road->kind, Kind::kChanged);
  EXPECT_EQ(old_road->change, "re-routed");
  EXPECT_EQ(new_road->kind, Kind::kChanged);
  EXPECT_EQ(new_road->change, "re-routed");
  EXPECT_NEAR(old_road->overlap, 0.6, 0.05);  // 180 of 300 m shared
  ASSERT_FALSE(old_road->changed_parts.empty());
  EXPECT_EQ(r.coverage_source, "tile_coverage");
}

TEST(DiffRules, NodataAndRoadPixelsAreNotRemoval) {
  const std::vector<Vec2> main_street = {{-150, 0}, {150, 0}}, south = {{0, 0}, {0, -150}},
                          side = {{100, 0}, {100, 150}};
  SurveyData from, to;
  from.survey.name = "old";
  to.survey.name = "new";
  // Two T's; the newer survey extracts neither and has no side street: the
  // first lies in a nodata hole, the second still shows road pixels along
  // its branches.
  from.intersections = {Junction(1, 0, 0, {90, 180, 270}), Junction(2, 100, 0, {0, 90, 270})};
  from.roads = {Road(1, main_street), Road(2, south), Road(3, side)};
  to.roads = {Road(11, {{-150, 0}, {-40, 0}}), Road(12, {{40, 0}, {150, 0}})};
  from.coverage = {Coverage({main_street, south, side})};
  to.coverage = {Coverage({main_street, south, side}, {-30, -160, 30, 30})};
  const DiffResult r = Diff(from, to, DiffOptions{});
  EXPECT_EQ(Find(r, false, 1, 0)->kind, Kind::kNotObserved);
  EXPECT_EQ(Find(r, false, 2, 0)->kind, Kind::kNotObserved);
  EXPECT_EQ(Find(r, true, 2, 0)->kind, Kind::kNotObserved);  // the south street, in the hole
  EXPECT_EQ(Find(r, true, 3, 0)->kind, Kind::kNotObserved);  // road pixels, not extracted
  EXPECT_EQ(r.intersections_by_kind[static_cast<int>(Kind::kRemoved)], 0);
  EXPECT_EQ(r.roads_by_kind[static_cast<int>(Kind::kRemoved)], 0);

  // The same with the side street really gone (no road pixels): removed.
  to.coverage = {Coverage({main_street, south}, {-30, -160, 30, 30})};
  const DiffResult gone = Diff(from, to, DiffOptions{});
  EXPECT_EQ(Find(gone, false, 2, 0)->kind, Kind::kRemoved);
  EXPECT_EQ(Find(gone, true, 3, 0)->kind, Kind::kRemoved);
}

}  // namespace
}  // namespace survey::diff

namespace survey::diff {
namespace {

// A junction the newer survey extracted 12 m off, with a branch traced
// astray (a crosswalk breaking the road pixels, seed 31): no road of the
// newer network is missing from the older one along its branches, so it is
// not an added junction.
TEST(DiffRules, JunctionExtractedElsewhereIsNotAdded) {
  const std::vector<Vec2> main_street = {{-150, 0}, {150, 0}}, south = {{0, 0}, {0, -150}};
  SurveyData from, to;
  from.survey.name = "old";
  to.survey.name = "new";
  from.intersections = {Junction(1, 0, 0, {90, 180, 270})};
  to.intersections = {Junction(11, 12, 0, {90, 160, 270})};
  from.roads = {Road(1, main_street), Road(2, south)};
  // The stray branch's piece of road is short (under min_change_length_m).
  to.roads = {Road(11, main_street), Road(12, south), Road(13, {{12, 0}, {16, -11}})};
  // The newer survey's pixels along the stray branch are road-like (what
  // the tracing followed), its network has only the short piece.
  from.coverage = {Coverage({main_street, south})};
  to.coverage = {Coverage({main_street, south, {{12, 0}, {22, -28}}})};
  const DiffResult r = Diff(from, to, DiffOptions{});
  const Change* stray = Find(r, false, 0, 11);
  ASSERT_NE(stray, nullptr);
  EXPECT_EQ(stray->kind, Kind::kNotObserved) << stray->reason;
  EXPECT_EQ(Find(r, false, 1, 0)->kind, Kind::kNotObserved);
  EXPECT_EQ(r.intersections_by_kind[static_cast<int>(Kind::kAdded)], 0);

  // With a real new street along that branch: added.
  const std::vector<Vec2> new_street = {
      {12, 0}, {12 + 120 * std::sin(160 * CV_PI / 180), 120 * std::cos(160 * CV_PI / 180)}};
  to.roads = {Road(11, main_street), Road(12, south), Road(13, new_street)};
  to.coverage = {Coverage({main_street, south, new_street})};
  const DiffResult added = Diff(from, to, DiffOptions{});
  EXPECT_EQ(Find(added, false, 0, 11)->kind, Kind::kAdded);
}

// A pair whose older branch the newer survey did not extract, over a
// rejected patch (a car, a shadow) that leaves two of the branch's four
// samples seen, both road: no lost branch.
TEST(DiffRules, BranchHalfUnseenIsNotLost) {
  const std::vector<Vec2> ew = {{-150, 0}, {150, 0}}, ns = {{0, 150}, {0, -150}};
  SurveyData from, to;
  from.survey.name = "old";
  to.survey.name = "new";
  from.intersections = {Junction(1, 0, 0, {0, 90, 180, 270})};
  to.intersections = {Junction(11, 0, 0, {0, 180, 270})};
  from.roads = {Road(1, ew), Road(2, ns)};
  to.roads = {Road(11, ew), Road(12, ns)};
  from.coverage = {Coverage({ew, ns})};
  to.coverage = {Coverage({ew, ns}, {9, -5, 13, 5})};
  const DiffResult r = Diff(from, to, DiffOptions{});
  const Change* c = Find(r, false, 1, 11);
  ASSERT_NE(c, nullptr);
  EXPECT_NE(c->kind, Kind::kChanged) << c->reason;
}

}  // namespace
}  // namespace survey::diff

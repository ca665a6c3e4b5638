// The lineage matcher as a pure function (ingest/lineage.h
// MatchIntersections, LineageHeads, LineageSearchBox): one test per matching
// tier, the order the tiers and distances are taken in, and the offset.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "survey/ingest/lineage.h"

namespace survey::ingest {
namespace {

constexpr double kLat = 37.06;
constexpr double kLon = -94.5;
constexpr double kMetreLon = 1.0 / (111412.9 * 0.79829);
constexpr double kMetreLat = 1.0 / 110992.0;

// A record `east_m`, `north_m` metres from (kLon, kLat).
store::IntersectionRecord Rec(int64_t id,
                              store::SurveyId survey,
                              store::LineageId lineage,
                              double east_m,
                              double north_m,
                              std::vector<double> azimuths) {
  store::IntersectionRecord x;
  x.id = id;
  x.survey_id = survey;
  x.lineage_id = lineage;
  x.persistence = 1;
  x.position = {kLon + east_m * kMetreLon, kLat + north_m * kMetreLat};
  x.branch_azimuths_deg = std::move(azimuths);
  x.angle_gaps_deg.assign(x.branch_azimuths_deg.size(), 0.0);
  x.branch_widths_m.assign(x.branch_azimuths_deg.size(), 8.0);
  return x;
}

const std::vector<double> kX = {0, 90, 180, 270};
const std::vector<double> kT = {0, 90, 270};

// The lineage each fresh id got (0: none).
std::map<int64_t, store::LineageId> Lineages(const LineageMatch& m) {
  std::map<int64_t, store::LineageId> out;
  for (const auto& u : m.updates) out[u.feature_id] = u.lineage_id;
  return out;
}

TEST(LineageMatch, Tier0EqualCountsWithinTheAzimuthGate) {
  const std::vector<store::IntersectionRecord> refs = {Rec(1, 1, 100, 0, 0, kX),
                                                       Rec(2, 1, 200, 100, 0, kX)};
  // The first 1 m off with branches 10 deg off; the second rotated by 45.
  const std::vector<store::IntersectionRecord> fresh = {
      Rec(11, 2, 11, 1, 0, {10, 100, 190, 280}), Rec(12, 2, 12, 100, 0, {45, 135, 225, 315})};
  LineageOptions o;
  const LineageMatch m = MatchIntersections(fresh, refs, o);
  EXPECT_EQ(Lineages(m), (std::map<int64_t, store::LineageId>{{11, 100}}));
  ASSERT_EQ(m.updates.size(), 1u);
  EXPECT_EQ(m.updates[0].persistence, 2);
  EXPECT_EQ(m.result.matched, 1);
  EXPECT_EQ(m.result.reference_intersections, 2);
  EXPECT_EQ(m.result.survey_intersections, 2);
  // A tighter azimuth gate refuses the first too.
  o.max_azimuth_diff_deg = 5.0;
  EXPECT_TRUE(MatchIntersections(fresh, refs, o).updates.empty());
}

TEST(LineageMatch, Tier1BranchSubsetOnlyWhenAllowed) {
  // A T seen where an X was (a branch not extracted): its branches are a
  // subset of the X's. Also 6 m away, beyond the partial tier's radius.
  const std::vector<store::IntersectionRecord> refs = {Rec(1, 1, 100, 0, 0, kX)};
  const std::vector<store::IntersectionRecord> fresh = {Rec(11, 2, 11, 6, 0, kT)};
  LineageOptions o;
  EXPECT_EQ(Lineages(MatchIntersections(fresh, refs, o)),
            (std::map<int64_t, store::LineageId>{{11, 100}}));
  o.allow_branch_subset = false;
  EXPECT_TRUE(MatchIntersections(fresh, refs, o).updates.empty());
  // Two-branch "intersections" never match a subset.
  o.allow_branch_subset = true;
  EXPECT_TRUE(MatchIntersections({Rec(11, 2, 11, 6, 0, {0, 180})}, refs, o).updates.empty());
}

TEST(LineageMatch, Tier2AllButOneInCommonOnlyWithinThePartialRadius) {
  // A T (E, S, W) seen with its north branch instead of the east one.
  const std::vector<store::IntersectionRecord> refs = {Rec(1, 1, 100, 0, 0, {90, 180, 270})};
  LineageOptions o;
  const std::vector<store::IntersectionRecord> near = {Rec(11, 2, 11, 1, 0, {0, 180, 270})};
  EXPECT_EQ(Lineages(MatchIntersections(near, refs, o)),
            (std::map<int64_t, store::LineageId>{{11, 100}}));
  const std::vector<store::IntersectionRecord> far = {Rec(11, 2, 11, 6, 0, {0, 180, 270})};
  EXPECT_TRUE(MatchIntersections(far, refs, o).updates.empty()) << "6 m > partial_radius_m 4";
  o.partial_radius_m = 7.0;
  EXPECT_EQ(MatchIntersections(far, refs, o).updates.size(), 1u);
  o.partial_radius_m = 0.0;
  EXPECT_TRUE(MatchIntersections(near, refs, o).updates.empty()) << "0 = off";
}

TEST(LineageMatch, LowerTiersAreTakenBeforeCloserPairs) {
  // A fresh T 1 m from an X (tier 1) and 5 m from a T (tier 0): the T's
  // lineage, though farther; the X's lineage is then free for nobody.
  const std::vector<store::IntersectionRecord> refs = {Rec(1, 1, 100, 0, 0, kX),
                                                       Rec(2, 1, 200, 6, 0, kT)};
  const std::vector<store::IntersectionRecord> fresh = {Rec(11, 2, 11, 1, 0, kT)};
  EXPECT_EQ(Lineages(MatchIntersections(fresh, refs)),
            (std::map<int64_t, store::LineageId>{{11, 200}}));
}

TEST(LineageMatch, OneToOneClosestFirst) {
  const std::vector<store::IntersectionRecord> refs = {Rec(1, 1, 100, 0, 0, kX)};
  const std::vector<store::IntersectionRecord> fresh = {Rec(11, 2, 11, 3, 0, kX),
                                                        Rec(12, 2, 12, 0, 1, kX)};
  EXPECT_EQ(Lineages(MatchIntersections(fresh, refs)),
            (std::map<int64_t, store::LineageId>{{12, 100}}));
}

TEST(LineageMatch, OffsetFromEqualCountPairs) {
  // Six X's 100 m apart, found again 2 m east and 1 m south.
  std::vector<store::IntersectionRecord> refs, fresh;
  for (int i = 0; i < 6; ++i) {
    refs.push_back(Rec(1 + i, 1, 100 + i, 100.0 * i, 0, kX));
    fresh.push_back(Rec(11 + i, 2, 11 + i, 100.0 * i + 2, -1, kX));
  }
  const LineageMatch m = MatchIntersections(fresh, refs);
  EXPECT_NEAR(m.result.offset_east_m, -2.0, 0.1);
  EXPECT_NEAR(m.result.offset_north_m, 1.0, 0.1);
  EXPECT_EQ(m.result.pairs, 6);
  EXPECT_EQ(m.result.matched, 6);
  // Fewer pairs than min_pairs: no offset, and 2.2 m still matches.
  LineageOptions o;
  o.min_pairs = 7;
  const LineageMatch none = MatchIntersections(fresh, refs, o);
  EXPECT_EQ(none.result.offset_east_m, 0.0);
  EXPECT_EQ(none.result.matched, 6);
}

TEST(LineageMatch, ReferenceOrderDoesNotMatter) {
  std::vector<store::IntersectionRecord> refs, fresh;
  for (int i = 0; i < 8; ++i) {
    refs.push_back(Rec(1 + i, 1, 100 + i, 7.0 * i, 0, i % 2 ? kX : kT));
    fresh.push_back(Rec(11 + i, 2, 11 + i, 7.0 * i + 3.5, 0, i % 3 ? kX : kT));
  }
  const LineageMatch a = MatchIntersections(fresh, refs);
  std::reverse(refs.begin(), refs.end());
  const LineageMatch b = MatchIntersections(fresh, refs);
  ASSERT_EQ(a.updates.size(), b.updates.size());
  for (size_t i = 0; i < a.updates.size(); ++i) {
    EXPECT_EQ(a.updates[i].feature_id, b.updates[i].feature_id);
    EXPECT_EQ(a.updates[i].lineage_id, b.updates[i].lineage_id);
  }
}

TEST(LineageMatch, NothingToMatch) {
  const LineageMatch empty = MatchIntersections({}, {Rec(1, 1, 100, 0, 0, kX)});
  EXPECT_TRUE(empty.updates.empty());
  EXPECT_EQ(empty.result.survey_intersections, 0);
  const LineageMatch no_refs = MatchIntersections({Rec(11, 2, 11, 0, 0, kX)}, {});
  EXPECT_EQ(no_refs.result.survey_intersections, 1);
  EXPECT_EQ(no_refs.result.reference_intersections, 0);
  EXPECT_EQ(no_refs.result.matched, 0);
}

TEST(LineageMatch, HeadsAreTheLatestEarlierMembers) {
  const std::vector<store::IntersectionRecord> heads = LineageHeads({Rec(1, 1, 100, 0, 0, kX),
                                                                     Rec(5, 3, 100, 0, 0, kX),
                                                                     Rec(3, 2, 100, 0, 0, kX),
                                                                     Rec(2, 1, 50, 0, 0, kX),
                                                                     Rec(9, 4, 60, 0, 0, kX),
                                                                     Rec(8, 5, 50, 0, 0, kX)},
                                                                    4);
  ASSERT_EQ(heads.size(), 2u);
  EXPECT_EQ(heads[0].lineage_id, 50);
  EXPECT_EQ(heads[0].id, 2) << "survey 5 is later than 4";
  EXPECT_EQ(heads[1].lineage_id, 100);
  EXPECT_EQ(heads[1].id, 5) << "survey 3, the latest before 4";
}

TEST(LineageMatch, SearchBoxIsTheExtentGrown) {
  LineageOptions o;
  const store::LonLatBox box =
      LineageSearchBox({Rec(1, 2, 1, 0, 0, kX), Rec(2, 2, 2, 100, 50, kX)}, o);
  const double grow_m = 2.0 * (o.search_radius_m + o.match_radius_m);
  EXPECT_NEAR(box.lat_min_deg, kLat - grow_m / 111000.0, 1e-9);
  EXPECT_NEAR(box.lat_max_deg, kLat + 50 * kMetreLat + grow_m / 111000.0, 1e-9);
  EXPECT_LT(box.lon_min_deg, kLon - grow_m * kMetreLon * 0.99);
  EXPECT_GT(box.lon_max_deg, kLon + (100 + grow_m) * kMetreLon * 0.99);
}

}  // namespace
}  // namespace survey::ingest

// Lineage matching on hand-made records: a known offset, a branch lost, a
// branch gained, a T seen with a different third branch and a rotated
// intersection.
#include "survey/ingest/lineage.h"

#include <gtest/gtest.h>

#include <cmath>

#include "store/store_support.h"
#include "test_support.h"

namespace survey::ingest {
namespace {

using testing::SampleIntersection;
using testing::SampleSurvey;

constexpr double kLat = 37.06;
constexpr double kLon = -94.5;
// Degrees per metre at kLat, to 0.1% (the test's tolerances are 5%).
constexpr double kMetreLon = 1.0 / (111412.9 * 0.79829);
constexpr double kMetreLat = 1.0 / 110992.0;

store::IntersectionRecord At(int i, double east_m, double north_m, std::vector<double> azimuths) {
  store::IntersectionRecord x =
      SampleIntersection(kLon + (100.0 * i + east_m) * kMetreLon, kLat + north_m * kMetreLat);
  x.branch_azimuths_deg = azimuths;
  x.angle_gaps_deg.assign(azimuths.size(), 0.0);
  for (size_t k = 0; k < azimuths.size(); ++k) {
    x.angle_gaps_deg[k] =
        std::fmod(azimuths[(k + 1) % azimuths.size()] - azimuths[k] + 360.0, 360.0);
  }
  x.branch_widths_m.assign(azimuths.size(), 8.0);
  return x;
}

// Survey 1: six X junctions, one more X and a T in a row 100 m apart; survey 2
// the same 2 m east and 1 m south, where the seventh lost a branch, the
// eighth (the T) gained one, and a ninth X is rotated by 45 degrees. Then two
// T's (E, S, W) seen in survey 2 with their north branch instead of the
// east one (N, S, W): the tenth in place, the eleventh 6 m farther east.
int MatchedWith(bool allow_subset, double partial_radius_m, LineageResult* out) {
  testing::TempDir tmp;
  store::Store st(tmp.Path("l.gpkg"), store::OpenMode::kCreate);
  const std::vector<double> x4 = {0, 90, 180, 270};
  std::vector<store::IntersectionRecord> one, two;
  for (int i = 0; i < 6; ++i) one.push_back(At(i, 0, 0, x4));
  one.push_back(At(6, 0, 0, x4));
  one.push_back(At(7, 0, 0, {0, 90, 270}));
  one.push_back(At(8, 0, 0, x4));
  one.push_back(At(9, 0, 0, {90, 180, 270}));
  one.push_back(At(10, 0, 0, {90, 180, 270}));
  for (int i = 0; i < 6; ++i) two.push_back(At(i, 2, -1, {1, 92, 179, 271}));
  two.push_back(At(6, 2, -1, {2, 91, 181}));
  two.push_back(At(7, 2, -1, {1, 90, 180, 271}));
  two.push_back(At(8, 2, -1, {45, 135, 225, 315}));
  two.push_back(At(9, 2, -1, {1, 181, 271}));
  two.push_back(At(10, 8, -1, {1, 181, 271}));
  const store::SurveyId s1 = st.CreateSurvey(SampleSurvey("one"));
  st.WriteTile(s1, "0_0", one, {});
  st.FinishSurvey(s1);
  const store::SurveyId s2 = st.CreateSurvey(SampleSurvey("two"));
  st.WriteTile(s2, "0_0", two, {});
  st.FinishSurvey(s2);
  LineageOptions options;
  options.allow_branch_subset = allow_subset;
  options.partial_radius_m = partial_radius_m;
  *out = MatchLineages(st, s2, options);
  // Which ones continue: the row index of every survey-2 record matched.
  int mask = 0;
  const auto first = st.Intersections(s1);
  for (const auto& r : st.Intersections(s2)) {
    for (size_t i = 0; i < first.size(); ++i) {
      if (r.lineage_id == first[i].lineage_id) mask |= 1 << i;
    }
  }
  return mask;
}

TEST(Lineage, OffsetRemovedAndChangedBranchCountsKeepTheirLineage) {
  LineageResult r;
  const int mask = MatchedWith(true, 4.0, &r);
  // reference = new + t, so t = (-2, +1) m.
  EXPECT_NEAR(r.offset_east_m, -2.0, 0.1);
  EXPECT_NEAR(r.offset_north_m, 1.0, 0.1);
  // Equal branch counts estimate the offset (azimuths are not compared
  // there): the six, the rotated X and the tenth (the eleventh, 6 m off the
  // others' offset, is an outlier).
  EXPECT_EQ(r.pairs, 8);
  EXPECT_EQ(r.matched, 9);
  EXPECT_EQ(mask, 0x2FF) << "all but the rotated X and the far T";

  const int strict = MatchedWith(false, 0.0, &r);
  EXPECT_EQ(r.matched, 6);
  EXPECT_EQ(strict, 0x3F) << "without subsets or partial matches only equal branch counts";

  // Partial matches alone (all but one branch in common, within 4 m) also
  // take the lost and the gained branch; within 7 m the eleventh too.
  EXPECT_EQ(MatchedWith(false, 4.0, &r), 0x2FF);
  EXPECT_EQ(MatchedWith(true, 7.0, &r), 0x6FF);
  EXPECT_EQ(r.matched, 10);
}

}  // namespace
}  // namespace survey::ingest

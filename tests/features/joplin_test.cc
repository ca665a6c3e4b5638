// Repeatability across imagery years, the property navigation depends on:
// intersections extracted from the Joplin 2009 and 2011 mosaics (the same
// streets before and after the 2011 tornado, 1-2 m misregistered) with the
// bundled default model. After removing the inter-year offset (the median
// displacement of nearest same-branch-count neighbours within 15 m), count
// the 2009 intersections found again in 2011 within 8 m with the same branch
// count (one-to-one, closest pairs first).
//
// Both years are also scored against the streets drawn by hand over the 2009
// mosaic (tests/data/joplin_roads.geojson, see tests/data/README.md): which
// extracted intersections are physical ones, and which physical ones are found
// in both years.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <tuple>

#include "survey/eval/evaluate.h"
#include "survey/features/extract.h"

#include "extract_support.h"
#include "test_support.h"

namespace survey::features {
namespace {

// One extraction per mosaic for all the tests of this file.
struct Year {
  ExtractResult result;
  raster::Image image;
};

const Year& ExtractYearOnce(const std::string& path) {
  static std::map<std::string, Year> years;
  auto it = years.find(path);
  if (it == years.end()) {
    Year y;
    y.result = testing::ExtractWithDefaultModel(path, &y.image);
    it = years.emplace(path, std::move(y)).first;
  }
  return it->second;
}

std::vector<Intersection> ExtractYear(const std::string& path) {
  return ExtractYearOnce(path).result.network.intersections;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

TEST(Joplin, IntersectionsRepeatAcrossYears) {
  SURVEY_REQUIRE_DATA(path2009, "joplin/joplin_2009_utm15n.tif");
  SURVEY_REQUIRE_DATA(path2011, "joplin/joplin_2011_utm15n.tif");
  const std::vector<Intersection> a = ExtractYear(path2009), b = ExtractYear(path2011);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  // Both mosaics are in UTM 15N: map coordinates are metres.
  std::vector<double> dx, dy;
  for (const Intersection& p : a) {
    const Intersection* best = nullptr;
    double best_d = 15.0;
    for (const Intersection& q : b) {
      const double d = cv::norm(q.position_map - p.position_map);
      if (q.n_branches == p.n_branches && d < best_d) {
        best_d = d;
        best = &q;
      }
    }
    if (best) {
      dx.push_back(best->position_map.x - p.position_map.x);
      dy.push_back(best->position_map.y - p.position_map.y);
    }
  }
  ASSERT_GE(dx.size(), 3u);
  const cv::Point2d offset(Median(dx), Median(dy));
  std::vector<std::tuple<double, size_t, size_t>> pairs;
  for (size_t i = 0; i < a.size(); ++i) {
    for (size_t j = 0; j < b.size(); ++j) {
      const double d = cv::norm(b[j].position_map - offset - a[i].position_map);
      if (d <= 8.0) pairs.emplace_back(d, i, j);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<uint8_t> used_a(a.size(), 0), used_b(b.size(), 0);
  int found = 0, same_branches = 0;
  for (const auto& [d, i, j] : pairs) {
    if (used_a[i] || used_b[j]) continue;
    used_a[i] = used_b[j] = 1;
    ++found;
    same_branches += a[i].n_branches == b[j].n_branches;
  }
  const double repeat = static_cast<double>(same_branches) / a.size();
  std::printf(
      "Joplin: 2009 %zu intersections, 2011 %zu; offset (%.2f, %.2f) m from %zu pairs; 2009 "
      "intersections found again in 2011 within 8 m: %d, with the same branch count: %d "
      "(%.3f)\n",
      a.size(),
      b.size(),
      offset.x,
      offset.y,
      dx.size(),
      found,
      same_branches,
      repeat);
  // Measured 2026-12-14: 69 and 31 intersections, 14 repeated (0.203) with
  // one Gaussian per class; 2026-12-15 with the bundled three-Gaussian
  // mixtures and road strips kept out of blobs (roads/blob_split.h): 44 and
  // 42, 25 found within 8 m, 17 with the same branch count (0.386). The
  // concrete streets that one Gaussian gave to background are road now, so
  // the grid is traced in both years; what is left: driveway junctions in
  // 2009, streets in the 2011 debris field broken at their cross streets.
  // 2026-12-25, dead ends narrower than a lane pruned at any length: 25 and
  // 31, 18 found, 12 with the same branch count (0.480; computed from the
  // `survey extract` outputs). 2026-12-25, split crossings merged by the
  // crossing's width (roads/graph.h): 23 and 30, 17 found, 12 with the
  // same branch count (0.522). The floor guards against regressions.
  EXPECT_GE(repeat, 0.48);
  // The offset is the mosaics' misregistration, 1-2 m per the data README.
  EXPECT_LT(cv::norm(offset), 3.0);
}

eval::EvaluationReport ScoreYear(const std::string& path, const testing::TempDir& dir) {
  const Year& y = ExtractYearOnce(path);
  // 8 m, 3 m, APLS 50 m / 4 m
  eval::EvaluationReport r = testing::ScoreNetwork(y.result.network,
                                                   y.image.georef,
                                                   testing::JoplinRoadsPath(),
                                                   dir,
                                                   std::filesystem::path(path).stem().string());
  // The junction points are written in the network's order: match indices
  // refer to its intersections.
  EXPECT_EQ(r.junctions.pred_count, static_cast<int>(y.result.network.intersections.size()));
  return r;
}

TEST(Joplin, ExtractedNetworksAgainstHandDrawnStreets) {
  SURVEY_REQUIRE_DATA(path2009, "joplin/joplin_2009_utm15n.tif");
  SURVEY_REQUIRE_DATA(path2011, "joplin/joplin_2011_utm15n.tif");
  testing::TempDir dir;
  const eval::EvaluationReport a = ScoreYear(path2009, dir), b = ScoreYear(path2011, dir);
  testing::PrintEvaluation("Joplin 2009", a);
  testing::PrintEvaluation("Joplin 2011", b);
  ASSERT_EQ(a.truth_lines, 20);
  ASSERT_EQ(a.junctions.truth_count, 27);
  ASSERT_EQ(b.junctions.truth_count, 27);

  // Physical intersections found in both years (each within 8 m of the
  // drawn one), and of those, with the same branch count in both.
  const auto& ia = ExtractYearOnce(path2009).result.network.intersections;
  const auto& ib = ExtractYearOnce(path2011).result.network.intersections;
  std::map<int, int> in_a;
  for (const eval::JunctionMatch& m : a.junctions.matches) in_a[m.truth] = m.pred;
  int both = 0, both_same = 0;
  for (const eval::JunctionMatch& m : b.junctions.matches) {
    auto it = in_a.find(m.truth);
    if (it == in_a.end()) continue;
    ++both;
    both_same += ia[it->second].n_branches == ib[m.pred].n_branches;
  }
  std::printf(
      "Joplin: of %d drawn intersections, %d found in both years, %d of them with the same "
      "branch count\n",
      a.junctions.truth_count,
      both,
      both_same);

  // Measured 2026-12-15 (bundled model, default options): 2009: 17 of 27
  // matched (P 0.607 R 0.630), completeness 0.686 correctness 0.603, APLS
  // 0.325; 2011: 23 of 27 (P 0.676 R 0.852), 0.758 / 0.677, APLS 0.500; 17 of
  // the 27 found in both years, 11 of them with the same branch count. (With
  // narrow dead ends pruned only to 30 m: P 0.462 / 0.548, R 0.667 / 0.852.)
  // 2009 is the harder year: its streets run under tree canopy (the street
  // at column 630-655 is traced with a gap at its north end) and driveways
  // add junctions; the tornado stripped the trees by 2011. Floors a little
  // under the measurement guard against regressions.
  // 2026-12-25, dead ends and one-node loops narrower than a lane (3 m)
  // pruned at any length (ExtractOptions::lane_width_m): 2009 17 of 25 (P
  // 0.680, F1 0.654), 0.676 / 0.624, APLS 0.330; 2011 23 of 31 (P 0.742, F1
  // 0.793), 0.758 / 0.695, APLS 0.516. The precision floors guard that gain.
  // 2026-12-25, an X that thinning split into two T's along a narrow street
  // merged (its width the crossing's; roads/graph.h): 2009 17 of 23 (P
  // 0.739, F1 0.680; same branch count 0.647 -> 0.765), 0.676 / 0.625, APLS
  // 0.330; 2011 23 of 30 (P 0.767, F1 0.807), 0.758 / 0.695, APLS 0.515; 17
  // found in both years, 13 with the same branch count.
  EXPECT_GE(a.junctions.matched, 15);
  EXPECT_GE(a.junctions.precision, 0.71);
  EXPECT_GE(a.junctions.f1, 0.66);
  EXPECT_GE(a.centrelines.completeness, 0.65);
  EXPECT_GE(a.centrelines.correctness, 0.60);
  EXPECT_GE(a.apls.apls, 0.30);
  EXPECT_GE(b.junctions.matched, 21);
  EXPECT_GE(b.junctions.precision, 0.73);
  EXPECT_GE(b.junctions.f1, 0.78);
  EXPECT_GE(b.centrelines.completeness, 0.72);
  EXPECT_GE(b.centrelines.correctness, 0.66);
  EXPECT_GE(b.apls.apls, 0.48);
  EXPECT_GE(both, 15);
  EXPECT_GE(both_same, 11);
}

}  // namespace
}  // namespace survey::features

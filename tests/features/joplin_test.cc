// Repeatability across imagery years, the property navigation depends on:
// intersections extracted from the Joplin 2009 and 2011 mosaics (the same
// streets before and after the 2011 tornado, 1-2 m misregistered) with the
// bundled default model. After removing the inter-year offset (the median
// displacement of nearest same-branch-count neighbours within 15 m), count
// the 2009 intersections found again in 2011 within 8 m with the same branch
// count (one-to-one, closest pairs first).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

#include "survey/features/extract.h"

#include "extract_support.h"
#include "test_support.h"

namespace survey::features {
namespace {

std::vector<Intersection> ExtractYear(const std::string& path) {
  return testing::ExtractWithDefaultModel(path).network.intersections;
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
  // The floor guards against regressions.
  EXPECT_GE(repeat, 0.34);
  // The offset is the mosaics' misregistration, 1-2 m per the data README.
  EXPECT_LT(cv::norm(offset), 3.0);
}

}  // namespace
}  // namespace survey::features

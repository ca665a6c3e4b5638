// Real data: Joplin 2009 then 2011 (default model) into one store through the
// CLI. `survey info` shows both surveys; the share of 2009 intersections
// whose lineage continues in 2011 and the estimated offset are reported and
// floored; ogrinfo lists both layers with their extents.
#include <GeographicLib/LocalCartesian.hpp>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdio>
#include <set>

#include "survey/ingest/lineage.h"
#include "survey/store/store.h"

#include "cli_support.h"
#include "test_support.h"

namespace survey {
namespace {

using testing::RunSurvey;
using Result = testing::CliResult;

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(IngestJoplin, TwoYearsIntoOneStoreKeepLineages) {
  SURVEY_REQUIRE_DATA(y2009, "joplin/joplin_2009_utm15n.tif");
  SURVEY_REQUIRE_DATA(y2011, "joplin/joplin_2011_utm15n.tif");
  testing::TempDir tmp;
  const std::string db = tmp.Path("joplin.gpkg");
  Result r = RunSurvey(
      "ingest --quiet --db " + db + " --survey joplin-2009 --date 2009-06-01 " + y2009, tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSurvey("ingest --db " + db + " --survey joplin-2011 --date 2011-06-01 " + y2011, tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::printf("%s", r.err.substr(r.err.rfind('\r') + 1).c_str());

  r = RunSurvey("info --db " + db, tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"name\": \"joplin-2009\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"name\": \"joplin-2011\""), std::string::npos) << r.out;
  EXPECT_EQ(Count(r.out, "\"status\": \"complete\""), 2u) << r.out;

  store::Store st(db, store::OpenMode::kReadOnly);
  const auto surveys = st.Surveys();
  ASSERT_EQ(surveys.size(), 2u);
  const auto old_ones = st.Intersections(surveys[0].id);
  const auto new_ones = st.Intersections(surveys[1].id);
  std::set<store::LineageId> continued;
  for (const auto& n : new_ones) {
    if (n.persistence == 2) continued.insert(n.lineage_id);
  }
  int continuing = 0;
  for (const auto& o : old_ones) continuing += continued.count(o.lineage_id) > 0;
  const std::optional<store::AlignmentRecord> alignment = st.Alignment(surveys[1].id);
  ASSERT_TRUE(alignment.has_value());
  const store::AlignmentRecord& a = *alignment;
  const double share = old_ones.empty() ? 0.0 : double(continuing) / old_ones.size();
  std::printf(
      "Joplin: %zu intersections in 2009, %zu in 2011; %d of the 2009 ones (%.1f%%) "
      "continue their lineage in 2011; offset (%.2f, %.2f) m from %d pairs\n",
      old_ones.size(),
      new_ones.size(),
      continuing,
      100.0 * share,
      a.offset_east_m,
      a.offset_north_m,
      a.pairs);
  EXPECT_EQ(continuing, a.matched);
  EXPECT_GE(old_ones.size(), 21u);
  // Measured (default model with three Gaussians per class, 1024 px tiles on
  // the 32 px alignment grid, 60 m overlap, split crossings merged, spurs
  // pruned again after joining everywhere, lineage matching within 10 m with
  // branch subsets, partial matches within 4 m and 30 deg azimuth agreement):
  // 39 intersections in 2009, 42 in 2011; 22 of the 2009 ones (56.4%)
  // continue in 2011, offset (-0.10, -2.27) m. The same with 768, 2048 and
  // 4096 px tiles (512: 41 in 2009, 22 continue). Before: 44 / 42 and 19
  // (43.2%), and tile-size dependent (43-54 in 2009 for 512-4096 px tiles:
  // the second spur pruning ran only when a merge happened anywhere in the
  // tile, and the pyramid's upsampling depended on the tile's size). The
  // 10 m and 4 m were chosen looking at these Joplin pairs (lineage.h), so
  // the share is not held out from them. The rest: missed in 2011 (debris)
  // or false (driveway, construction-site) junctions in 2009. Then narrow
  // dead ends (driveways, under 4 m wide) pruned up to 60 m instead of 30 m
  // (features::ExtractOptions::narrow_spur_length_m, chosen on the Joplin
  // street truth): 28 in 2009, 34 in 2011, 19 of the 2009 ones (67.9%)
  // continue; the 3 fewer continuing were driveway junctions seen twice.
  // 2026-12-25, dead ends narrower than a lane pruned at any length
  // (ExtractOptions::lane_width_m): 25 and 31, 18 (72%) continue. Then
  // an X that thinning split into two T's merged by the crossing's width
  // (roads::MergeCloseJunctions; against the street truth 2 false junctions
  // fewer in 2009, 1 in 2011, none of the true ones lost): 23 and 30, 17
  // (73.9%) continue.
  EXPECT_GE(continuing, 16);
  EXPECT_GT(share, 0.7);

  // The result does not depend on the tile size: 2009 again with 2048 px
  // tiles gives the same intersections within 1 m.
  const std::string db2 = tmp.Path("joplin_2048.gpkg");
  r = RunSurvey("ingest --quiet --tile-size 2048 --db " + db2 +
                    " --survey joplin-2009 --date 2009-06-01 " + y2009,
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  {
    store::Store other(db2, store::OpenMode::kReadOnly);
    const auto big = other.Intersections(other.Surveys().at(0).id);
    EXPECT_EQ(big.size(), old_ones.size());
    const GeographicLib::LocalCartesian plane(37.07, -94.5, 0.0);
    auto en = [&](const store::IntersectionRecord& x) {
      double e = 0, n = 0, u = 0;
      plane.Forward(x.position.lat_deg, x.position.lon_deg, 0.0, e, n, u);
      return cv::Point2d(e, n);
    };
    int unmatched = 0;
    for (const auto& o : old_ones) {
      double best = 1e9;
      for (const auto& b : big) best = std::min(best, cv::norm(en(o) - en(b)));
      unmatched += best > 1.0;
    }
    EXPECT_EQ(unmatched, 0) << "of " << old_ones.size() << " 2009 intersections (1024 px tiles)";
  }

  if (std::system("which ogrinfo >/dev/null 2>&1") != 0) {
    std::printf("ogrinfo not installed: layer listing not checked\n");
    return;
  }
  const std::string cmd = "ogrinfo -ro -so -al " + db + " >" + tmp.Path("ogrinfo.txt") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << testing::Slurp(tmp.Path("ogrinfo.txt"));
  const std::string info = testing::Slurp(tmp.Path("ogrinfo.txt"));
  EXPECT_NE(info.find("Layer name: intersections"), std::string::npos) << info;
  EXPECT_NE(info.find("Layer name: roads"), std::string::npos) << info;
  EXPECT_GE(Count(info, "Extent: ("), 2u) << info;
  EXPECT_EQ(info.find("ERROR"), std::string::npos) << info;
}

}  // namespace
}  // namespace survey

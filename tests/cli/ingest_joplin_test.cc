// Real data: Joplin 2009 then 2011 (default model) into one store through the
// CLI. `survey info` shows both surveys; the share of 2009 intersections
// whose lineage continues in 2011 and the estimated offset are reported and
// floored; ogrinfo lists both layers with their extents.
#include <gtest/gtest.h>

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
  Result r = RunSurvey("ingest --quiet --db " + db + " --survey joplin-2009 --date 2009-06-01 " +
                           y2009,
                       tmp);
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
  std::printf("Joplin: %zu intersections in 2009, %zu in 2011; %d of the 2009 ones (%.1f%%) "
              "continue their lineage in 2011; offset (%.2f, %.2f) m from %d pairs\n",
              old_ones.size(), new_ones.size(), continuing, 100.0 * share, a.offset_east_m,
              a.offset_north_m, a.pairs);
  EXPECT_EQ(continuing, a.matched);
  EXPECT_GE(old_ones.size(), 35u);
  // Measured (default model with three Gaussians per class, 1024 px tiles,
  // 60 m overlap, lineage matching with branch subsets and 30 deg azimuth
  // agreement, road strips kept out of blobs): 44 intersections in 2009, 42
  // in 2011; 19 of the 2009 ones (43.2%) continue in 2011, offset (-0.35,
  // -2.23) m from 10 pairs (without the strips: 45 and 41, 17). Before:
  // 70 and 29, 8 (11.4%) with one Gaussian per class, equal branch counts
  // only and 20 deg. Not a majority: 22 of 45 had a 2011 intersection
  // within 8 m at all (after the offset); the rest are missed in 2011 or
  // are false (driveway) junctions in 2009. Floor two matches below.
  EXPECT_GE(continuing, 17);
  EXPECT_GE(share, 0.38);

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

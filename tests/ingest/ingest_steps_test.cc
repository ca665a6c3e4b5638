// The named steps of Ingest (ingest/ingest_steps.h), each on its own: the
// start of a run in the store (new survey, --resume), a new survey's record,
// the tiles to extract and the ids a resumed tile gets back.
#include "survey/ingest/ingest_steps.h"

#include <gtest/gtest.h>

#include "survey/classify/default_model.h"
#include "survey/util/error.h"
#include "survey/util/sha256.h"

#include "ingest/ingest_support.h"
#include "store/store_support.h"
#include "test_support.h"

namespace survey::ingest {
namespace {

using testing::SampleIntersection;
using testing::SampleSurvey;

// A store with survey "one" (SampleSurvey: date 2009-05-12, parameters
// {"knot_spacing_m":12}) that has tile "0_0" with two intersections
// written and is still ingesting.
std::string InterruptedStore(const testing::TempDir& tmp, bool finish = false) {
  const std::string path = tmp.Path("s.gpkg");
  store::Store st(path, store::OpenMode::kCreate);
  const store::SurveyId s = st.CreateSurvey(SampleSurvey("one"));
  st.WriteTile(s, "0_0", {SampleIntersection(-94.5, 37.0), SampleIntersection(-94.4, 37.1)}, {});
  if (finish) st.FinishSurvey(s);
  return path;
}

IngestOptions ResumeOptions() {
  IngestOptions o;
  o.survey_name = "one";
  o.acquisition_date = "2009-05-12";
  o.resume = true;
  return o;
}

TEST(IngestSteps, ResumePointHasTheWrittenTilesAndTheirIds) {
  testing::TempDir tmp;
  const store::Store st(InterruptedStore(tmp), store::OpenMode::kReadOnly);
  const StartPoint p = ResumePoint(st, ResumeOptions(), "{\"knot_spacing_m\":12}");
  EXPECT_EQ(p.survey, st.FindSurvey("one")->id);
  EXPECT_EQ(p.completed, (std::set<std::string>{"0_0"}));
  ASSERT_EQ(p.completed_ids.count("0_0"), 1u);
  EXPECT_EQ(p.completed_ids.at("0_0").size(), 2u);
  EXPECT_LT(p.completed_ids.at("0_0")[0], p.completed_ids.at("0_0")[1]);
}

TEST(IngestSteps, ResumeRefusedForOtherOptionsOrSurveys) {
  testing::TempDir tmp;
  const std::string path = InterruptedStore(tmp);
  const store::Store st(path, store::OpenMode::kReadOnly);
  IngestOptions o = ResumeOptions();
  o.acquisition_date = "2009-05-13";
  EXPECT_THROW(ResumePoint(st, o, "{\"knot_spacing_m\":12}"), OptionError);
  EXPECT_THROW(ResumePoint(st, ResumeOptions(), "{\"knot_spacing_m\":13}"), OptionError);
  o = ResumeOptions();
  o.survey_name = "two";
  EXPECT_THROW(ResumePoint(st, o, "{\"knot_spacing_m\":12}"), InputError);
  testing::TempDir done;
  const store::Store complete(InterruptedStore(done, true), store::OpenMode::kReadOnly);
  EXPECT_THROW(ResumePoint(complete, ResumeOptions(), "{\"knot_spacing_m\":12}"), InputError);
}

TEST(IngestSteps, ExistingSurveyNameRefused) {
  testing::TempDir tmp;
  const store::Store st(InterruptedStore(tmp), store::OpenMode::kReadOnly);
  IngestOptions o;
  o.survey_name = "one";
  try {
    RefuseExistingSurvey(st, o);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a survey named 'one' already exists"), std::string::npos)
        << e.what();
  }
  o.survey_name = "two";
  EXPECT_NO_THROW(RefuseExistingSurvey(st, o));
}

TEST(IngestSteps, NewSurveyRecordHashesTheInputsAndTheModel) {
  const testing::IngestScene& scene = testing::SharedIngestScene();
  const raster::SurveySource source({scene.year1}, false, 1);
  IngestOptions o;
  o.survey_name = "y1";
  o.acquisition_date = "2009-08-08";
  o.sensor = "synthetic";
  o.model_path = scene.model;
  const store::SurveyRecord r = NewSurveyRecord(o, source, "{\"a\":1}");
  EXPECT_EQ(r.name, "y1");
  EXPECT_EQ(r.acquisition_date, "2009-08-08");
  EXPECT_EQ(r.sensor, "synthetic");
  ASSERT_EQ(r.source_files.size(), 1u);
  int64_t size = 0;
  EXPECT_EQ(r.source_files[0].sha256, Sha256OfFile(scene.year1, &size));
  EXPECT_EQ(r.source_files[0].size_bytes, size);
  EXPECT_EQ(r.gsd_m, source.info().gsd_m);
  EXPECT_EQ(r.extraction_parameters_json, "{\"a\":1}");
  EXPECT_EQ(r.model_hash, Sha256OfFile(scene.model));
  o.model_path.clear();
  const std::string_view yaml = classify::DefaultModelYaml(source.info().layout, r.gsd_m);
  EXPECT_EQ(NewSurveyRecord(o, source, "{}").model_hash, Sha256Hex(yaml.data(), yaml.size()));
}

TEST(IngestSteps, TilesToExtractSkipCompletedOnlyWhenSharded) {
  const raster::TileGrid grid(300, 200, 100, 0);  // 3 x 2 tiles
  std::set<std::string> completed = {TileKey(grid.At(0), grid), TileKey(grid.At(2), grid)};
  IngestOptions o;
  int skipped = 0;
  EXPECT_EQ(TilesToExtract(o, grid, completed, &skipped), (std::vector<int>{0, 1, 2, 3, 4, 5}))
      << "unsharded, every tile feeds the stitcher";
  EXPECT_EQ(skipped, 0);
  o.shard = raster::Shard::Parse("1/2");
  EXPECT_EQ(TilesToExtract(o, grid, completed, &skipped), (std::vector<int>{4}));
  EXPECT_EQ(skipped, 2);
}

TEST(IngestSteps, ResumedTileIdsFollowTheWriteOrder) {
  const std::vector<store::IntersectionRecord> tile = {SampleIntersection(-94.4, 37.1),
                                                       SampleIntersection(-94.5, 37.0),
                                                       SampleIntersection(-94.45, 37.05)};
  const std::vector<size_t> order = store::IntersectionWriteOrder(tile);
  const std::vector<store::IntersectionId> ids = ResumedTileIds({10, 11, 12}, tile, "0_0");
  ASSERT_EQ(ids.size(), 3u);
  for (size_t i = 0; i < order.size(); ++i) EXPECT_EQ(ids[order[i]], 10 + static_cast<int>(i));
  EXPECT_THROW(ResumedTileIds({10, 11}, tile, "0_0"), CheckError);
}

}  // namespace
}  // namespace survey::ingest

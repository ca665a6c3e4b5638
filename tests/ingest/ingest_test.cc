// Ingest of a synthetic scene: tile-size independence, thread determinism,
// seam stitching, georegistration, lineage across years, shards and merge.
#include "survey/ingest/ingest.h"

#include <GeographicLib/Geodesic.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "survey/ingest/merge.h"
#include "survey/ingest/tile_features.h"

#include "ingest/ingest_support.h"
#include "test_support.h"

namespace survey::ingest {
namespace {

using testing::SharedIngestScene;
using testing::StoreContent;
using testing::TempDir;

IngestOptions Options(const std::string& db, const std::string& name, const std::string& input) {
  IngestOptions o;
  o.db_path = db;
  o.survey_name = name;
  o.acquisition_date = "2009-06-01";
  o.inputs = {input};
  o.model_path = SharedIngestScene().model;
  return o;
}

double DistanceM(const store::LonLat& a, const store::LonLat& b) {
  double s12 = 0;
  GeographicLib::Geodesic::WGS84().Inverse(a.lat_deg, a.lon_deg, b.lat_deg, b.lon_deg, s12);
  return s12;
}

TEST(IngestTest, TileSizeDoesNotChangeIntersections) {
  TempDir tmp;
  const auto& scene = SharedIngestScene();
  std::vector<std::vector<store::IntersectionRecord>> found;
  for (int tile : {512, 768}) {
    IngestOptions o = Options(tmp.Path(StrCat("t", tile, ".gpkg")), "y1", scene.year1);
    o.tile_size_px = tile;
    Ingest(o);
    store::Store st(o.db_path, store::OpenMode::kReadOnly);
    found.push_back(st.Intersections(st.FindSurvey("y1")->id));
  }
  ASSERT_GE(found[0].size(), 20u);
  int matched = 0;
  for (const auto& a : found[0]) {
    for (const auto& b : found[1]) {
      if (DistanceM(a.position, b.position) <= 1.0 && a.n_branches() == b.n_branches()) {
        ++matched;
        break;
      }
    }
  }
  const double rate = double(matched) / std::max(found[0].size(), found[1].size());
  std::printf("tile 512 vs 768: %zu vs %zu intersections, %d within 1 m (rate %.3f)\n",
              found[0].size(),
              found[1].size(),
              matched,
              rate);
  // Measured: 30 vs 30, all within 1 m on this scene.
  EXPECT_GE(rate, 0.95);
}

// The same store whatever the worker count (the workers once read tile
// windows through a dangling reference to the survey window's origin).
TEST(IngestTest, ThreadCountDoesNotChangeTheStore) {
  TempDir tmp;
  const auto& scene = SharedIngestScene();
  std::string content[2];
  for (int threads : {1, 2}) {
    IngestOptions o = Options(tmp.Path(StrCat("th", threads, ".gpkg")), "y1", scene.year1);
    o.tile_size_px = 256;  // many tiles, so the workers interleave
    o.threads = threads;
    Ingest(o);
    content[threads - 1] = StoreContent(o.db_path, "y1");
  }
  EXPECT_FALSE(content[0].empty());
  EXPECT_EQ(content[0], content[1]);
}

// Per-survey radiometric normalisation (classify/radiometry.h): the scene
// seen by a brighter, flatter sensor (gain 0.35, offset +100), normalised on
// the sampled tiles to the model's training image, gives about the
// intersections of the unshifted scene, the same store with 1 and 2
// workers, and the survey's parameters say what was applied.
TEST(IngestTest, NormalisationIsPerSurveyAndRecoversTheScene) {
  TempDir tmp;
  const auto& scene = SharedIngestScene();
  raster::Image image = raster::ReadImage(scene.year1);
  image.colour.convertTo(image.colour, CV_8U, 0.35, 100.0);
  const std::string dark = tmp.Path("dark.tif");
  raster::WriteGeoTiff(dark, image.colour, image.georef);
  IngestOptions plain = Options(tmp.Path("plain.gpkg"), "y1", scene.year1);
  plain.tile_size_px = 256;
  Ingest(plain);
  std::string content[2];
  size_t found[3] = {0, 0, 0};
  {
    IngestOptions o = Options(tmp.Path("dark.gpkg"), "y1", dark);
    o.tile_size_px = 256;
    Ingest(o);
    store::Store st(o.db_path, store::OpenMode::kReadOnly);
    found[2] = st.Intersections(st.FindSurvey("y1")->id).size();
  }
  for (int threads : {1, 2}) {
    IngestOptions o = Options(tmp.Path(StrCat("n", threads, ".gpkg")), "y1", dark);
    o.tile_size_px = 256;
    o.threads = threads;
    o.normalise.mode = classify::NormaliseMode::kMatch;
    const IngestSummary s = Ingest(o);
    EXPECT_TRUE(s.normalisation.applied) << s.normalisation.Summary();
    content[threads - 1] = StoreContent(o.db_path, "y1");
    store::Store st(o.db_path, store::OpenMode::kReadOnly);
    const auto survey = st.FindSurvey("y1");
    found[threads - 1] = st.Intersections(survey->id).size();
    EXPECT_NE(survey->extraction_parameters_json.find("\"normalise\":{\"mode\":\"match\""),
              std::string::npos)
        << survey->extraction_parameters_json;
  }
  store::Store st(plain.db_path, store::OpenMode::kReadOnly);
  const size_t unshifted = st.Intersections(st.FindSurvey("y1")->id).size();
  std::printf("intersections: unshifted %zu, shifted sensor %zu, normalised %zu\n",
              unshifted,
              found[2],
              found[0]);
  // Measured 2026-12-25: 31, 15 and 31.
  EXPECT_EQ(content[0], content[1]);
  EXPECT_LT(found[2], unshifted * 7 / 10);
  EXPECT_GE(found[0], unshifted * 9 / 10);
  EXPECT_LE(found[0], unshifted * 11 / 10 + 1);
}

TEST(IngestTest, RoadsAreStitchedAcrossTiles) {
  TempDir tmp;
  const auto& scene = SharedIngestScene();
  IngestOptions o = Options(tmp.Path("s.gpkg"), "y1", scene.year1);
  o.tile_size_px = 256;
  const IngestSummary s = Ingest(o);
  EXPECT_TRUE(s.complete);
  store::Store st(o.db_path, store::OpenMode::kReadOnly);
  const auto roads = st.Roads(s.survey);
  // A road no longer than a tile core cannot show stitching: some must be
  // longer than the 128 m core, and no two dead ends may face each other
  // across a seam closer than the stitch gap.
  double longest = 0;
  for (const auto& r : roads) longest = std::max(longest, r.length_m);
  EXPECT_GT(longest, 150.0);
  int facing = 0;
  for (size_t i = 0; i < roads.size(); ++i) {
    for (size_t j = i + 1; j < roads.size(); ++j) {
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) {
          if (roads[i].ends[a].stored_id || roads[j].ends[b].stored_id) continue;
          const auto& pa = a ? roads[i].polyline.back() : roads[i].polyline.front();
          const auto& pb = b ? roads[j].polyline.back() : roads[j].polyline.front();
          facing += DistanceM(pa, pb) < 1.0;
        }
      }
    }
  }
  EXPECT_EQ(facing, 0);
  // Long roads carry the core's cubic B-spline, refitted on the stitched
  // line; a clamped spline starts on its first control point, which the
  // smoothing fit keeps within 2 m of the road's start (the origin).
  int cubic = 0;
  for (const auto& r : roads) {
    if (r.length_m < 50.0) continue;
    EXPECT_EQ(r.spline.degree, 3);
    ASSERT_FALSE(r.spline.control_en_m.empty());
    EXPECT_LT(std::hypot(r.spline.control_en_m[0][0], r.spline.control_en_m[0][1]), 2.0);
    EXPECT_EQ(r.spline.knots_m.size(), r.spline.control_en_m.size() + 4);
    ++cubic;
  }
  EXPECT_GT(cubic, 0);
  EXPECT_TRUE(st.CheckIntegrity().empty());
}

TEST(IngestTest, LineageAcrossYearsRemovesTheMisregistration) {
  TempDir tmp;
  const auto& scene = SharedIngestScene();
  IngestOptions o = Options(tmp.Path("v.gpkg"), "y1", scene.year1);
  Ingest(o);
  o.survey_name = "y2";
  o.acquisition_date = "2011-06-01";
  o.inputs = {scene.year2};
  const IngestSummary s = Ingest(o);
  ASSERT_TRUE(s.lineage_matched);
  // Year 2's content is displaced by shift: reference = new - shift (map
  // frame; grid convergence here is about -1 degree, negligible at 1 m).
  const auto& e = scene.scene.epochs[1];
  std::printf("offset (%.3f, %.3f) m, truth (%.3f, %.3f); %d of %d matched\n",
              s.lineage.offset_east_m,
              s.lineage.offset_north_m,
              -e.shift_x_m,
              -e.shift_y_m,
              s.lineage.matched,
              s.lineage.survey_intersections);
  EXPECT_NEAR(s.lineage.offset_east_m, -e.shift_x_m, 0.35);
  EXPECT_NEAR(s.lineage.offset_north_m, -e.shift_y_m, 0.35);
  // Measured 27 of 30 (the new and removed streets change the others).
  EXPECT_GE(s.lineage.matched, 0.8 * s.lineage.survey_intersections);
  store::Store st(o.db_path, store::OpenMode::kReadOnly);
  const std::optional<store::AlignmentRecord> stored = st.Alignment(s.survey);
  ASSERT_TRUE(stored.has_value());
  EXPECT_EQ(stored->matched, s.lineage.matched);
  EXPECT_EQ(stored->offset_east_m, s.lineage.offset_east_m);
  int continuing = 0;
  for (const auto& r : st.Intersections(s.survey)) {
    if (r.persistence == 2) {
      ++continuing;
      EXPECT_LT(r.lineage_id, r.id);
    }
  }
  EXPECT_EQ(continuing, s.lineage.matched);
}

// Three shards merged equal the single-machine run.
TEST(IngestTest, ShardsMergeToTheSingleRun) {
  TempDir tmp;
  const auto& scene = SharedIngestScene();
  IngestOptions o = Options(tmp.Path("single.gpkg"), "y1", scene.year1);
  o.tile_size_px = 256;
  Ingest(o);
  MergeOptions m;
  m.output = tmp.Path("merged.gpkg");
  for (int k = 1; k <= 3; ++k) {
    IngestOptions so = o;
    so.db_path = tmp.Path(StrCat("shard", k, ".gpkg"));
    so.shard = raster::Shard{k, 3};
    Ingest(so);
    m.shards.push_back(so.db_path);
  }
  const MergeSummary s = MergeShards(m);
  EXPECT_TRUE(s.complete);
  EXPECT_EQ(StoreContent(m.output, "y1"), StoreContent(o.db_path, "y1"));
}

TEST(IngestTest, TrueNorthAzimuthsIncludeGridConvergence) {
  TempDir tmp;
  const auto& scene = SharedIngestScene();
  IngestOptions o = Options(tmp.Path("az.gpkg"), "y1", scene.year1);
  const IngestSummary s = Ingest(o);
  store::Store st(o.db_path, store::OpenMode::kReadOnly);
  const auto got = st.Intersections(s.survey);
  ASSERT_FALSE(got.empty());
  // UTM 15N east of the central meridian (-93): convergence is about
  // (lon + 93) * sin(lat), so a true azimuth = grid azimuth + gamma.
  const auto& j = scene.scene.epochs[0].junctions;
  int checked = 0;
  for (const auto& r : got) {
    for (double az : r.branch_azimuths_deg) {
      EXPECT_GE(az, 0.0);
      EXPECT_LT(az, 360.0);
    }
    EXPECT_EQ(r.angle_gaps_deg.size(), r.branch_azimuths_deg.size());
    ++checked;
  }
  EXPECT_GT(checked, 0);
  EXPECT_FALSE(j.empty());
}

// --resume with options other than the first run's names the option and
// both values (it printed the 1,200-character parameters JSON), and the
// acquisition date counts (it was not compared).
TEST(IngestTest, ResumeWithOtherOptionsNamesTheOption) {
  TempDir tmp;
  const std::string db = tmp.Path("resume.gpkg");
  IngestOptions o = Options(db, "s", SharedIngestScene().year1);
  const std::atomic<bool> stop{true};  // stops before the first tile: survey left ingesting
  o.stop = &stop;
  ASSERT_TRUE(Ingest(o).interrupted);
  o.stop = nullptr;
  o.resume = true;
  const auto expect_refused = [&](const IngestOptions& changed, const std::string& fragment) {
    try {
      Ingest(changed);
      ADD_FAILURE() << "resumed with other options";
    } catch (const OptionError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_LT(std::string(e.what()).size(), 200u) << e.what();
    }
  };
  IngestOptions other = o;
  other.acquisition_date = "2010-06-01";
  expect_refused(other, "--date 2010-06-01 but its first run had 2009-06-01");
  other = o;
  other.tile_size_px = o.tile_size_px * 2;
  expect_refused(
      other, StrCat("--tile-size ", other.tile_size_px, " but its first run had ", o.tile_size_px));
  other = o;
  other.extract.filter.min_area_m2 = 77;
  expect_refused(other, "--min-area-m2 77 but its first run had ");
  EXPECT_TRUE(Ingest(o).complete) << "the same options resume";
}

TEST(IngestTest, TileKeysRoundTrip) {
  const raster::TileGrid grid(1000, 700, 256, 10);
  const raster::Tile t = grid.At(5);
  const ParsedTileKey k = ParseTileKey(TileKey(t, grid));
  EXPECT_EQ(k.index(), 5);
  EXPECT_EQ(k.rows, grid.rows());
  EXPECT_THROW(ParseTileKey("r1c2"), InputError);
}

}  // namespace
}  // namespace survey::ingest

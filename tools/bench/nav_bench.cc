// Per-frame onboard time (Table 3 of the seed) at 1024x768 on one thread, by
// module: projection (ground grid and warp), extraction (its stages), region
// query, matching. Issue target: <= 33 ms median in total (the paper: 1.1 s).
// Frames are rendered from the second year of a generated 768 m suburb at
// 0.5 m GSD (400 m above ground, fx 800 px) along a track; the map is the
// first year's truth as a store; the prediction is 5 m and 1 degree off.
//   build/tools/nav_bench --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "survey/classify/training.h"
#include "survey/nav/frame_features.h"
#include "survey/nav/matcher.h"

#include "../../tests/nav/nav_support.h"
#include "../../tests/sim_support.h"

namespace {

using namespace survey;

struct Frame {
  raster::Image image;
  geo::CameraPose predicted;
};

struct Fixture {
  std::unique_ptr<testing::SceneWorld> world;
  classify::Model model;
  geo::PinholeCamera camera;
  std::vector<Frame> frames;
  std::string db;
  std::unique_ptr<store::Store> store;

  Fixture() {
    cv::setNumThreads(1);
    sim::SceneOptions o;
    o.years = 1;
    std::vector<classify::TrainingImage> training;
    for (uint64_t seed : {201, 202, 203}) {
      o.seed = seed;
      training.push_back(testing::TrainingImageFromEpoch(sim::GenerateScene(o).epochs[0], o.gsd_m));
    }
    model = classify::Train(training, classify::TrainOptions{});
    o.seed = 200;
    o.years = 2;
    o.width_m = o.height_m = 768.0;
    world = std::make_unique<testing::SceneWorld>(o);
    camera.width_px = 1024;
    camera.height_px = 768;
    camera.fx_px = camera.fy_px = 800.0;
    camera.cx_px = 511.5;
    camera.cy_px = 383.5;
    db = (std::filesystem::temp_directory_path() / "nav_bench_truth.gpkg").string();
    std::filesystem::remove(db);
    world->WriteTruthStore(db, 0);
    store = std::make_unique<store::Store>(db, store::OpenMode::kReadOnly);
    // A track north-east across the scene, heading 30 degrees, 10 frames.
    for (int k = 0; k < 10; ++k) {
      const Eigen::Vector2d p(-60.0 + 12.0 * k, -35.0 + 7.0 * k);
      Frame f;
      f.image = world->Render(camera, testing::NadirPose(p, 400.0, 30.0), 1);
      f.predicted = testing::NadirPose(p + Eigen::Vector2d(3.0, 4.0), 400.0, 29.0);
      frames.push_back(std::move(f));
    }
  }
  ~Fixture() { std::filesystem::remove(db); }
};

Fixture& Get() {
  static Fixture f;
  return f;
}

void BM_OnboardFrame(benchmark::State& state) {
  Fixture& f = Get();
  nav::FrameGridOptions grid;
  grid.north_up = state.range(0) != 0;
  nav::FrameFeatureExtractor extractor(f.model, features::ExtractOptions{}, f.camera, grid);
  nav::Matcher matcher(*f.store, f.world->ned(), nav::MatcherOptions{});
  const Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * 25.0;
  double projection = 0, classify = 0, filter = 0, thin = 0, graph = 0, describe = 0, query = 0,
         match = 0;
  int n = 0, fixes = 0, detected = 0, matched = 0;
  size_t k = 0;
  for (auto _ : state) {
    const Frame& fr = f.frames[k++ % f.frames.size()];
    nav::FrameTimes t;
    const nav::GroundFeatures g = extractor.Extract(fr.image, 0.0, fr.predicted, 0.0, &t);
    const nav::MatchResult r = matcher.Match(g, fr.predicted.position_ned_m.head<2>(), cov);
    projection += t.projection_ms;
    classify += t.extraction.classify_ms;
    filter += t.extraction.filter_ms;
    thin += t.extraction.thin_ms;
    graph += t.extraction.graph_ms;
    describe += t.extraction.describe_ms;
    query += r.query_ms;
    match += r.match_ms;
    fixes += r.status == nav::MatchStatus::kFix;
    detected += static_cast<int>(g.intersections.size());
    matched += r.status == nav::MatchStatus::kFix && r.thread == nav::MatchThread::kPattern
                   ? r.matched
                   : 0;
    ++n;
  }
  state.counters["projection_ms"] = projection / n;
  state.counters["classify_ms"] = classify / n;
  state.counters["filter_ms"] = filter / n;
  state.counters["thin_ms"] = thin / n;
  state.counters["graph_join_ms"] = graph / n;
  state.counters["describe_ms"] = describe / n;
  state.counters["query_ms"] = query / n;
  state.counters["match_ms"] = match / n;
  state.counters["fix_share"] = static_cast<double>(fixes) / n;
  state.counters["x_detected"] = static_cast<double>(detected) / n;
  state.counters["x_matched"] = static_cast<double>(matched) / n;
  state.counters["region_queries"] = static_cast<double>(matcher.region_queries());
}
// Argument: 0 = heading-aligned ground grid (default), 1 = north-up.
BENCHMARK(BM_OnboardFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Matching alone on one frame's features, the region cached.
void BM_Match(benchmark::State& state) {
  Fixture& f = Get();
  nav::FrameFeatureExtractor extractor(f.model, features::ExtractOptions{}, f.camera);
  const Frame& fr = f.frames[0];
  const nav::GroundFeatures g = extractor.Extract(fr.image, 0.0, fr.predicted, 0.0);
  nav::Matcher matcher(*f.store, f.world->ned(), nav::MatcherOptions{});
  const Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * 25.0;
  matcher.Match(g, fr.predicted.position_ned_m.head<2>(), cov);
  for (auto _ : state) {
    benchmark::DoNotOptimize(matcher.Match(g, fr.predicted.position_ned_m.head<2>(), cov));
  }
  state.counters["intersections"] = static_cast<double>(g.intersections.size());
  state.counters["roads"] = static_cast<double>(g.roads.size());
}
BENCHMARK(BM_Match)->Unit(benchmark::kMicrosecond);

// A region refresh (QueryEllipse + QueryRoadsBox and the conversion to NED)
// every call: no cache margin and a prediction that jumps.
void BM_RegionQuery(benchmark::State& state) {
  Fixture& f = Get();
  nav::FrameFeatureExtractor extractor(f.model, features::ExtractOptions{}, f.camera);
  const Frame& fr = f.frames[0];
  const nav::GroundFeatures g = extractor.Extract(fr.image, 0.0, fr.predicted, 0.0);
  nav::MatcherOptions o;
  o.cache_margin_m = 0.0;
  nav::Matcher matcher(*f.store, f.world->ned(), o);
  const Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * 25.0;
  double query = 0.0;
  int n = 0;
  for (auto _ : state) {
    const Eigen::Vector2d p =
        fr.predicted.position_ned_m.head<2>() + Eigen::Vector2d((n % 2) ? 1.0 : -1.0, 0.0);
    query += matcher.Match(g, p, cov).query_ms;
    ++n;
  }
  state.counters["query_ms"] = query / n;
  state.counters["map_intersections"] = matcher.cached_intersections();
  state.counters["map_roads"] = matcher.cached_roads();
}
BENCHMARK(BM_RegionQuery)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

// End-to-end `survey ingest` throughput (issue 4 target: >= 10 Mpx/s on this
// 2-core machine): a generated 2048x2048 px (4.2 Mpx) scene at 0.5 m, the
// bundled default model, 2 worker threads, into a fresh store each
// iteration (SHA-256 of the input, tiling, GDAL reads, extraction, seams,
// store writes, lineage; the survey is the store's first, so lineage finds
// no references). A model trained on the scene's truth is used (see Scene).
// Run as
//   build/tools/ingest_bench --benchmark_repetitions=3
//       --benchmark_report_aggregates_only=true
// The Mpx_per_s counter counts core pixels (each source pixel once).
// Arguments: tile size (px), overlap (m), threads.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "survey/classify/training.h"
#include "survey/ingest/ingest.h"
#include "survey/sim/scene.h"
#include "survey/util/process.h"

namespace {

using namespace survey;

// The scene and a model trained on its truth (the bundled default model
// finds almost no intersections in synthetic scenes, which would make the
// extraction and the store writes unrealistically cheap).
struct Scene {
  std::string dir, image, model;
  Scene() {
    dir = (std::filesystem::temp_directory_path() / "survey_ingest_bench").string();
    image = dir + "/year1.tif";
    model = dir + "/model.yml";
    if (!std::filesystem::exists(model)) {
      sim::SceneOptions o;
      o.seed = 7;
      o.years = 1;
      o.width_m = 1024.0;
      o.height_m = 1024.0;
      const sim::Scene scene = sim::GenerateScene(o);
      sim::WriteScene(scene, dir);
      classify::TrainingImage ti;
      ti.image = sim::ImageOfEpoch(scene.epochs[0], o.gsd_m);
      ti.gsd_m = o.gsd_m;
      ti.labels = scene.epochs[0].labels;
      ti.source = scene.epochs[0].name;
      classify::Train({ti}, {}).Save(model);
    }
  }
};

const Scene& TheScene() {
  static const Scene s;
  return s;
}

// Once at start-up, as the survey binary's main() does.
const bool kHeapTuned = (KeepLargeBuffersInTheHeap(), true);

void BM_Ingest(benchmark::State& state) {
  const Scene& scene = TheScene();
  ingest::IngestOptions o;
  o.db_path = scene.dir + "/bench.gpkg";
  o.survey_name = "bench";
  o.acquisition_date = "2011-06-01";
  o.inputs = {scene.image};
  o.model_path = scene.model;
  o.tile_size_px = static_cast<int>(state.range(0));
  o.overlap_m = static_cast<double>(state.range(1));
  o.threads = static_cast<int>(state.range(2));
  double megapixels = 0.0;
  int64_t intersections = 0, roads = 0, tiles = 0;
  ingest::IngestSummary::Phases phases;
  for (auto _ : state) {
    state.PauseTiming();
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(o.db_path + suffix);
    state.ResumeTiming();
    const ingest::IngestSummary s = ingest::Ingest(o);
    megapixels += s.megapixels;
    intersections = s.intersections;
    roads = s.roads;
    tiles = s.tiles_total;
    phases.setup_s += s.phases.setup_s;
    phases.hash_s += s.phases.hash_s;
    phases.extract_wait_s += s.phases.extract_wait_s;
    phases.write_s += s.phases.write_s;
    phases.lineage_s += s.phases.lineage_s;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["setup_ms"] = 1e3 * phases.setup_s / n;
  state.counters["hash_ms"] = 1e3 * phases.hash_s / n;
  state.counters["wait_ms"] = 1e3 * phases.extract_wait_s / n;
  state.counters["write_ms"] = 1e3 * phases.write_s / n;
  state.counters["lineage_ms"] = 1e3 * phases.lineage_s / n;
  state.counters["Mpx_per_s"] = benchmark::Counter(megapixels, benchmark::Counter::kIsRate);
  state.counters["intersections"] = static_cast<double>(intersections);
  state.counters["roads"] = static_cast<double>(roads);
  state.counters["tiles"] = static_cast<double>(tiles);
}
BENCHMARK(BM_Ingest)
    ->ArgNames({"tile", "overlap_m", "threads"})
    ->Args({1024, 60, 2})  // the defaults on this machine
    ->Args({1024, 60, 1})
    ->Args({512, 60, 2})
    ->Args({1024, 30, 2})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

}  // namespace

BENCHMARK_MAIN();

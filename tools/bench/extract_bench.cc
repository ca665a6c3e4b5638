// Times the whole extraction core (features, classification, filtering,
// thinning, graph, joining, splines, junctions, descriptors) of a 1024x768
// frame on one thread, in total and per stage (issue target: <= 25 ms median
// in total). The frame is a crop of a generated synthetic suburb at 0.5 m
// (the same every run); the model is trained on three other scenes.
//   build/tools/extract_bench --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "survey/classify/training.h"
#include "survey/features/extract.h"
#include "survey/sim/scene.h"

#include "../../tests/sim_support.h"

namespace {

using namespace survey;

struct Fixture {
  raster::Image frame;
  classify::Model model;
  Fixture() {
    cv::setNumThreads(1);
    std::vector<classify::TrainingImage> training;
    sim::SceneOptions o;
    o.years = 1;
    for (uint64_t seed : {201, 202, 203}) {
      o.seed = seed;
      training.push_back(testing::TrainingImageFromEpoch(sim::GenerateScene(o).epochs[0], o.gsd_m));
    }
    model = classify::Train(training, classify::TrainOptions{});
    o.seed = 200;
    const sim::Epoch e = sim::GenerateScene(o).epochs[0];
    frame = testing::TrainingImageFromEpoch(e, o.gsd_m).image;
    const cv::Rect crop(0, 0, 1024, 768);
    frame.colour = frame.colour(crop).clone();
    frame.valid = frame.valid(crop).clone();
  }
};

Fixture& Get() {
  static Fixture f;
  return f;
}

void BM_Extract(benchmark::State& state) {
  Fixture& f = Get();
  features::ExtractOptions options;
  options.work_gsd_m = static_cast<double>(state.range(0));
  features::NetworkExtractor extractor(f.model, options);
  features::ExtractResult r;
  features::StageTimes sum;
  int n = 0;
  for (auto _ : state) {
    extractor.Extract(f.frame, 0.5, &r);
    sum.classify_ms += r.times.classify_ms;
    sum.filter_ms += r.times.filter_ms;
    sum.thin_ms += r.times.thin_ms;
    sum.graph_ms += r.times.graph_ms;
    sum.describe_ms += r.times.describe_ms;
    ++n;
  }
  state.counters["classify_ms"] = sum.classify_ms / n;
  state.counters["filter_ms"] = sum.filter_ms / n;
  state.counters["thin_ms"] = sum.thin_ms / n;
  state.counters["graph_join_ms"] = sum.graph_ms / n;
  state.counters["describe_ms"] = sum.describe_ms / n;
  state.counters["intersections"] = static_cast<double>(r.network.intersections.size());
}
// Argument: the working resolution in metres (0 = the frame's 0.5 m; 1 =
// block-reduced to 1 m, ExtractOptions::work_gsd_m).
BENCHMARK(BM_Extract)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

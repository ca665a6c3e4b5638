// Times pixel feature computation and ML classification of a 1024x768 frame on
// one thread (issue target: <= 12 ms median for both). Run as
//   build/tools/classify_bench --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true
// The frame is a 1024x768 crop of ../shared/data/vegas when present (else a
// procedural textured frame). With Vegas, the model is trained on the frame
// from its SpaceNet centrelines (as tests/classify/vegas_test.cc), so the
// label structure, and with it the coarse-to-fine work, is realistic; without
// it, from four label stripes (same dimension, 7 features).
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "survey/classify/classifier.h"
#include "survey/classify/default_model.h"
#include "survey/classify/labels.h"
#include "survey/classify/training.h"
#include "survey/raster/raster.h"

namespace {

using namespace survey;

struct Fixture {
  raster::Image frame;
  classify::Model model;
  double gsd_m = 0.5;

  Fixture() {
    cv::setNumThreads(1);
    const char* env = std::getenv("SURVEY_DATA_DIR");
    const std::string dir = env ? env : SURVEY_BENCH_DATA_DIR;
    const std::string vegas = dir + "/vegas/vegas_img0_rgb.tif";
    if (std::filesystem::exists(vegas)) {
      raster::RasterReader reader(vegas);
      frame = reader.Read(cv::Rect(0, 0, 1024, 768));
      gsd_m = frame.gsd_m;
    } else {
      frame.layout = raster::BandLayout::kRgb;
      frame.colour = cv::Mat(768, 1024, CV_8UC3);
      cv::randn(frame.colour, cv::Scalar(110, 120, 100), cv::Scalar(30, 30, 30));
      cv::GaussianBlur(frame.colour, frame.colour, cv::Size(0, 0), 2.0);
      frame.valid = cv::Mat(768, 1024, CV_8UC1, cv::Scalar(255));
    }
    classify::TrainingImage ti;
    ti.image = frame;
    ti.gsd_m = gsd_m;
    const std::string roads = dir + "/vegas/vegas_img0_roads.geojson";
    if (std::filesystem::exists(vegas) && std::filesystem::exists(roads)) {
      classify::VectorLabelOptions vo;
      vo.line_width_m = 4.0;
      vo.background_beyond_m = 12.0;
      ti.labels =
          classify::RasterizeVectorLabels(roads, frame.georef, frame.colour.size(), gsd_m, vo);
    } else {
      ti.labels = cv::Mat(frame.colour.size(), CV_8UC1);
      for (int k = 0; k < 4; ++k) {
        ti.labels(cv::Rect(k * 256, 0, 256, 768)).setTo(classify::kClasses[k]);
      }
    }
    model = classify::Train({ti}, classify::TrainOptions{});
  }
};

Fixture& Get() {
  static Fixture f;
  return f;
}

void BM_Features(benchmark::State& state) {
  Fixture& f = Get();
  classify::FeatureExtractor fx(f.model.features);
  classify::FeatureStack stack;
  for (auto _ : state) {
    fx.Compute(f.frame, f.gsd_m, &stack);
    benchmark::DoNotOptimize(stack.planes[0].data);
  }
}
BENCHMARK(BM_Features)->Unit(benchmark::kMillisecond);

// The whole-image part of the features (8-bit L, pyramid, Gabor bank at
// reduced resolution); the rest is computed row by row.
void BM_FeaturesPrepare(benchmark::State& state) {
  Fixture& f = Get();
  classify::FeatureExtractor fx(f.model.features);
  for (auto _ : state) {
    fx.Prepare(f.frame, f.gsd_m);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FeaturesPrepare)->Unit(benchmark::kMillisecond);

// Every feature row into a one-row buffer (what ImageClassifier does),
// without the Prepare().
void BM_FeatureRows(benchmark::State& state) {
  Fixture& f = Get();
  classify::FeatureExtractor fx(f.model.features);
  fx.Prepare(f.frame, f.gsd_m);
  const int d = static_cast<int>(fx.names().size()), w = fx.size().width;
  std::vector<float> rows(static_cast<size_t>(d) * w);
  std::vector<float*> dst;
  for (int k = 0; k < d; ++k) dst.push_back(rows.data() + static_cast<size_t>(k) * w);
  for (auto _ : state) {
    for (int r = 0; r < fx.size().height; ++r) fx.ComputeRow(r, dst.data());
    benchmark::DoNotOptimize(rows.data());
  }
}
BENCHMARK(BM_FeatureRows)->Unit(benchmark::kMillisecond);

void BM_MajorityFilter(benchmark::State& state) {
  Fixture& f = Get();
  classify::ImageClassifier classifier(f.model);
  cv::Mat labels, work, scratch;
  classifier.Classify(f.frame, f.gsd_m, &labels);
  for (auto _ : state) {
    labels.copyTo(work);
    classify::MajorityFilter3x3(&work, &scratch);
    benchmark::DoNotOptimize(work.data);
  }
}
BENCHMARK(BM_MajorityFilter)->Unit(benchmark::kMillisecond);

void BM_ClassifyOnly(benchmark::State& state) {
  Fixture& f = Get();
  classify::FeatureExtractor fx(f.model.features);
  classify::FeatureStack stack;
  fx.Compute(f.frame, f.gsd_m, &stack);
  classify::ClassifierOptions options;
  options.coarse_to_fine = state.range(0) != 0;
  classify::Classifier classifier(f.model, options);
  cv::Mat labels;
  for (auto _ : state) {
    classifier.Classify(stack, f.frame.valid, &labels);
    benchmark::DoNotOptimize(labels.data);
  }
}
// Argument: 1 = coarse-to-fine, 0 = every pixel exactly (the default).
// Both from whole feature planes.
BENCHMARK(BM_ClassifyOnly)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// The figure: ImageClassifier, features computed row by row and
// classified at once.
// Argument 0: the frame's own one-Gaussian-per-class model (4 entries);
// 1: the bundled default model (three-Gaussian mixtures, 10 entries).
void BM_FeaturesAndClassify(benchmark::State& state) {
  Fixture& f = Get();
  const classify::Model& model =
      state.range(0) == 0 ? f.model : classify::DefaultModel(raster::BandLayout::kRgb);
  classify::ImageClassifier classifier(model);
  cv::Mat labels;
  for (auto _ : state) {
    classifier.Classify(f.frame, f.gsd_m, &labels);
    benchmark::DoNotOptimize(labels.data);
  }
  state.counters["model_entries"] = static_cast<double>(model.classes.size());
}
BENCHMARK(BM_FeaturesAndClassify)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

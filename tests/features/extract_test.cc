// The extraction chain on synthetic scenes (exact truth) and degenerate input.
#include "survey/features/extract.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "survey/classify/training.h"
#include "survey/sim/scene.h"

#include "sim_support.h"

namespace survey::features {
namespace {

const classify::Model& SyntheticModel() {
  static const classify::Model model = [] {
    std::vector<classify::TrainingImage> training;
    for (uint64_t seed : {101, 102, 103}) {
      sim::SceneOptions o;
      o.seed = seed;
      o.years = 1;
      training.push_back(testing::TrainingImageFromEpoch(sim::GenerateScene(o).epochs[0], o.gsd_m));
    }
    return classify::Train(training, classify::TrainOptions{});
  }();
  return model;
}

// Baseline of the first extraction chain (no joining, splines or junction
// post-processing yet): junction recall and precision at 8 m on a held-out
// scene. Measured 2026-12-14; the road-network issue raises these floors.
TEST(Extract, SyntheticJunctionsBaseline) {
  sim::SceneOptions o;
  o.seed = 100;
  o.years = 1;
  const sim::Scene scene = sim::GenerateScene(o);
  const sim::Epoch& e = scene.epochs[0];
  NetworkExtractor extractor(SyntheticModel(), ExtractOptions{});
  ExtractResult r;
  raster::Image image = testing::TrainingImageFromEpoch(e, o.gsd_m).image;
  extractor.Extract(image, o.gsd_m, &r);
  // Greedy matching within 8 m.
  std::vector<bool> used(r.network.intersections.size(), false);
  int matched = 0, same_branches = 0;
  for (const auto& j : e.junctions) {
    int best = -1;
    double best_d = 8.0;
    for (size_t i = 0; i < r.network.intersections.size(); ++i) {
      if (used[i]) continue;
      const auto& p = r.network.intersections[i].position_map;
      const double d = std::hypot(p.x - j.x_m, p.y - j.y_m);
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(i);
      }
    }
    if (best >= 0) {
      used[best] = true;
      ++matched;
      same_branches += r.network.intersections[best].n_branches ==
                       static_cast<int>(j.branch_azimuths_deg.size());
    }
  }
  const double recall = static_cast<double>(matched) / e.junctions.size();
  const double precision = static_cast<double>(matched) / r.network.intersections.size();
  std::printf(
      "synthetic seed 100: %zu truth junctions, %zu extracted, recall %.3f precision %.3f "
      "branch-count agreement %.3f; %.0f ms\n",
      e.junctions.size(),
      r.network.intersections.size(),
      recall,
      precision,
      matched ? static_cast<double>(same_branches) / matched : 0.0,
      r.times.total_ms());
  EXPECT_GE(recall, 0.85);
  EXPECT_GE(precision, 0.55);
}

TEST(Extract, DegenerateImagesGiveEmptyOrSaneResults) {
  NetworkExtractor extractor(SyntheticModel(), ExtractOptions{});
  ExtractResult r;
  // No road at all: uniform grass colour.
  raster::Image grass;
  grass.layout = raster::BandLayout::kRgb;
  grass.colour = cv::Mat(200, 300, CV_8UC3, cv::Scalar(60, 130, 70));
  grass.valid = cv::Mat(200, 300, CV_8UC1, cv::Scalar(255));
  extractor.Extract(grass, 0.5, &r);
  EXPECT_TRUE(r.network.intersections.empty());
  EXPECT_TRUE(r.network.roads.empty());
  // All road: one asphalt-coloured image (a blob, not a network).
  raster::Image asphalt = grass;
  asphalt.colour = cv::Mat(200, 300, CV_8UC3, cv::Scalar(100, 102, 104));
  extractor.Extract(asphalt, 0.5, &r);
  EXPECT_TRUE(r.network.intersections.empty());
  // One pixel.
  raster::Image one = grass;
  one.colour = cv::Mat(1, 1, CV_8UC3, cv::Scalar(100, 102, 104));
  one.valid = cv::Mat(1, 1, CV_8UC1, cv::Scalar(255));
  extractor.Extract(one, 0.5, &r);
  EXPECT_TRUE(r.network.roads.empty());
  // Nodata everywhere.
  raster::Image none = asphalt;
  none.valid.setTo(0);
  extractor.Extract(none, 0.5, &r);
  EXPECT_TRUE(r.network.roads.empty());
}

}  // namespace
}  // namespace survey::features

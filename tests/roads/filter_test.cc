// Road component filtering (seed 3.2) on a held-out synthetic scene: the
// scene's truth objects say where the parking lots, road-coloured roofs and
// glare patches are; none of them may survive as road.
#include "survey/roads/filter.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <cstring>

#include "survey/classify/classes.h"
#include "survey/classify/classifier.h"
#include "survey/sim/scene.h"

#include "sim_support.h"

namespace survey::roads {
namespace {

// The filter brings the reduced blob mask back to full resolution as each
// pixel taking its block's value (x / f, y / f): what cv::resize's
// INTER_NEAREST does for a whole factor, which the filter used before.
TEST(Filter, BlockEnlargementEqualsNearestResize) {
  cv::RNG rng(3);
  for (int f = 2; f <= 5; ++f) {
    cv::Mat small(37 + f, 101 + 3 * f, CV_8UC1);
    rng.fill(small, cv::RNG::UNIFORM, 0, 256);
    cv::Mat resized;
    cv::resize(small, resized, cv::Size(small.cols * f, small.rows * f), 0, 0, cv::INTER_NEAREST);
    int differ = 0;
    for (int y = 0; y < resized.rows; ++y) {
      for (int x = 0; x < resized.cols; ++x) {
        differ += resized.at<uint8_t>(y, x) != small.at<uint8_t>(y / f, x / f);
      }
    }
    EXPECT_EQ(differ, 0) << f;
  }
}

// OpenCV's allocator, but new buffers hold garbage: output written only in
// part shows.
class DirtyAllocator : public cv::MatAllocator {
 public:
  cv::UMatData* allocate(int dims,
                         const int* sizes,
                         int type,
                         void* data,
                         size_t* step,
                         cv::AccessFlag flags,
                         cv::UMatUsageFlags usage) const override {
    cv::UMatData* u = std_->allocate(dims, sizes, type, data, step, flags, usage);
    if (u != nullptr && data == nullptr) std::memset(u->data, 0xa5, u->size);
    return u;
  }
  bool allocate(cv::UMatData* u, cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    return std_->allocate(u, flags, usage);
  }
  void deallocate(cv::UMatData* u) const override { std_->deallocate(u); }

 private:
  cv::MatAllocator* std_ = cv::Mat::getStdAllocator();
};

// The component image holds each component's label on exactly its area's
// pixels and 0 elsewhere (it is written row by row, gaps included), and the
// components are the 8-connected ones of its non-zero pixels.
TEST(Filter, ComponentImageHoldsExactlyTheComponents) {
  // Static: buffers it allocates may be freed after the test.
  static DirtyAllocator dirty;
  struct Restore {
    cv::MatAllocator* previous = cv::Mat::getDefaultAllocator();
    ~Restore() { cv::Mat::setDefaultAllocator(previous); }
  } restore;
  cv::Mat::setDefaultAllocator(&dirty);
  cv::RNG rng(5);
  for (int trial = 0; trial < 3; ++trial) {
    cv::Mat labels(240 + 17 * trial, 333 + 40 * trial, CV_8UC1, cv::Scalar(classify::kBackground));
    for (int k = 0; k < 40; ++k) {
      cv::line(labels,
               {rng.uniform(0, labels.cols), rng.uniform(0, labels.rows)},
               {rng.uniform(0, labels.cols), rng.uniform(0, labels.rows)},
               cv::Scalar(classify::kRoad),
               rng.uniform(1, 12));
    }
    const double gsd_m = 0.5;
    const FilterResult r = FilterRoads(labels, gsd_m, FilterOptions{});
    ASSERT_GT(r.components.size(), 3u);
    double area_px = 0.0;
    for (const RoadComponent& c : r.components) {
      const int n = cv::countNonZero(r.components_image == c.label);
      EXPECT_EQ(n, std::lround(c.area_m2 / (gsd_m * gsd_m))) << c.label;
      area_px += n;
    }
    EXPECT_EQ(cv::countNonZero(r.components_image), area_px);
    cv::Mat reference;
    const int n = cv::connectedComponents(r.components_image != 0, reference, 8, CV_32S);
    EXPECT_EQ(n - 1, static_cast<int>(r.components.size()));
  }
}

TEST(Filter, SyntheticLotsRoofsAndGlareAreNotRoad) {
  const classify::Model& model = testing::ModelOfSeeds101To103();
  int checked[3] = {0, 0, 0}, kept_count[3] = {0, 0, 0};
  for (uint64_t seed : {100, 104, 105}) {
    sim::SceneOptions o;
    o.seed = seed;
    o.years = 1;
    const sim::Scene scene = sim::GenerateScene(o);
    const sim::Epoch& e = scene.epochs[0];
    classify::ImageClassifier classifier(model);
    cv::Mat labels;
    classifier.Classify(sim::ImageOfEpoch(e, o.gsd_m), o.gsd_m, &labels);
    const FilterResult r = FilterRoads(labels, o.gsd_m, FilterOptions{});
    for (const sim::TruthObject& object : e.objects) {
      std::vector<cv::Point> outline;
      for (const cv::Point2d& p : object.outline_m) {
        double px, py;
        e.georef.map_from_pixel.PixelFromMap(p.x, p.y, &px, &py);
        outline.emplace_back(static_cast<int>(std::lround(px)), static_cast<int>(std::lround(py)));
      }
      cv::Mat inside = cv::Mat::zeros(labels.size(), CV_8UC1);
      cv::fillPoly(inside, std::vector<std::vector<cv::Point>>{outline}, cv::Scalar(255));
      // A lot's access strip and the road along its edge are road: score the
      // object's interior, 3 m in from its outline.
      cv::erode(inside, inside, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(13, 13)));
      const int area = cv::countNonZero(inside);
      if (area < 20) continue;
      const int as_road = cv::countNonZero(inside & r.road_mask);
      const int k = object.label == sim::kTruthParking        ? 0
                    : object.label == sim::kTruthRoadLikeRoof ? 1
                                                              : 2;
      ++checked[k];
      const bool kept = as_road > 0.05 * area;
      kept_count[k] += kept;
      if (kept) {
        std::printf("seed %llu: object kind %d kept as road (%d of %d px)\n",
                    static_cast<unsigned long long>(seed),
                    k,
                    as_road,
                    area);
      }
    }
  }
  std::printf("kept as road: %d of %d lots, %d of %d road-coloured roofs, %d of %d glare\n",
              kept_count[0],
              checked[0],
              kept_count[1],
              checked[1],
              kept_count[2],
              checked[2]);
  ASSERT_GT(checked[0], 0);
  ASSERT_GT(checked[1], 0);
  ASSERT_GT(checked[2], 0);
  EXPECT_EQ(kept_count[0], 0);  // every lot cut
  EXPECT_EQ(kept_count[2], 0);  // no glare patch is road
  // A roof joined to its street by a driveway of the same colour stays in
  // the road component (measured: 2 of 43); the spur rule keeps it out of
  // the network (Extract.SyntheticAccuracyFloors).
  EXPECT_LE(kept_count[1], 0.1 * checked[1]);
}

}  // namespace
}  // namespace survey::roads

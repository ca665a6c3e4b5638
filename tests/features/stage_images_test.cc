// The extraction's stage images (features/stage_images.h) on a hand-made
// result at a working scale of 2: what each image draws, and where.
#include "survey/features/stage_images.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "survey/classify/classes.h"

#include "test_support.h"

namespace survey::features {
namespace {

constexpr int kScale = 2;
const cv::Vec3b kGrey(100, 100, 100);

// A 40 x 40 grey input, so 20 x 20 working pixels: component 1 (a road) on
// row 2, component 2 (compact) on row 4, a cut blob at (3, 6), glare moved to
// water at (5, 8); a graph branch on row 12, a bridge on row 15, an
// intersection at working (10, 10) with one branch east, a road with a node.
void MakeResult(raster::Image* image, ExtractResult* r) {
  image->colour = cv::Mat(40, 40, CV_8UC3, cv::Scalar(100, 100, 100));
  image->valid = cv::Mat(40, 40, CV_8UC1, cv::Scalar(255));
  image->gsd_m = 0.5;
  r->scale = kScale;
  const cv::Size work(20, 20);
  r->labels = cv::Mat(work, CV_8UC1, cv::Scalar(classify::kBackground));
  r->filter.labels = r->labels.clone();
  r->filter.components_image = cv::Mat::zeros(work, CV_32SC1);
  r->filter.blob_mask = cv::Mat::zeros(work, CV_8UC1);
  r->filter.components.resize(2);
  r->filter.components[0].label = 1;
  r->filter.components[0].verdict = roads::ComponentVerdict::kRoad;
  r->filter.components[1].label = 2;
  r->filter.components[1].verdict = roads::ComponentVerdict::kCompact;
  for (int x = 0; x < 20; ++x) {
    r->filter.components_image.at<int>(2, x) = 1;
    r->filter.components_image.at<int>(4, x) = 2;
  }
  r->filter.blob_mask.at<uint8_t>(6, 3) = 255;
  r->labels.at<uint8_t>(8, 5) = classify::kRoad;
  r->filter.labels.at<uint8_t>(8, 5) = classify::kWater;
  r->skeleton = cv::Mat::zeros(work, CV_8UC1);
  r->skeleton.at<uint8_t>(7, 7) = 255;
  roads::GraphBranch branch;
  for (int x = 0; x < 6; ++x) branch.pixels.emplace_back(x, 12);
  r->graph.branches.push_back(branch);
  r->join.bridges.emplace_back(cv::Point2d(10, 15), cv::Point2d(18, 15));
  Intersection in;
  in.position_px = {20.5, 20.5};  // working (10, 10)
  in.branch_azimuths_deg = {90.0};
  r->network.intersections.push_back(in);
  Road road;
  road.centreline_px = {{0.5, 36.5}, {38.5, 36.5}};  // working row 18
  road.nodes_px = {{20.5, 36.5}};
  r->network.roads.push_back(road);
}

cv::Vec3b Blend(const cv::Vec3b& base, const cv::Vec3b& colour) {
  return base * 0.4 + colour * 0.6;
}

TEST(StageImages, SixImagesInOrderAtTheWorkingResolution) {
  raster::Image image;
  ExtractResult r;
  MakeResult(&image, &r);
  const std::vector<StageImage> s = RenderStageImages(image, r);
  ASSERT_EQ(s.size(), 6u);
  const char* names[] = {"a_segmentation.png",
                         "b_components.png",
                         "c_skeleton.png",
                         "d_network.png",
                         "e_joining.png",
                         "f_spline_nodes.png"};
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(s[i].name, names[i]);
    EXPECT_EQ(s[i].image.size(), cv::Size(20, 20)) << names[i];
  }
  EXPECT_EQ(s[0].image.at<cv::Vec3b>(8, 5),
            classify::ColourizeLabels(r.labels).at<cv::Vec3b>(8, 5));
  EXPECT_EQ(s[2].image.type(), CV_8UC1);
  EXPECT_EQ(s[2].image.at<uint8_t>(7, 7), 255);
}

TEST(StageImages, ComponentsColouredByVerdictBlobsAndGlare) {
  raster::Image image;
  ExtractResult r;
  MakeResult(&image, &r);
  const cv::Mat b = RenderStageImages(image, r)[1].image;
  EXPECT_EQ(b.at<cv::Vec3b>(2, 9), Blend(kGrey, {0, 230, 255})) << "road: yellow";
  EXPECT_EQ(b.at<cv::Vec3b>(4, 9), Blend(kGrey, {255, 0, 255})) << "compact: magenta";
  EXPECT_EQ(b.at<cv::Vec3b>(6, 3), Blend(kGrey, {0, 140, 255})) << "cut blob: orange";
  EXPECT_EQ(b.at<cv::Vec3b>(8, 5), cv::Vec3b(255, 255, 0)) << "glare to water: cyan";
  EXPECT_EQ(b.at<cv::Vec3b>(10, 10), kGrey) << "elsewhere the image";
}

TEST(StageImages, NetworkJoiningAndNodesAtWorkingPixels) {
  raster::Image image;
  ExtractResult r;
  MakeResult(&image, &r);
  const std::vector<StageImage> s = RenderStageImages(image, r);
  const cv::Vec3b red(0, 0, 255), yellow(0, 255, 255), green(0, 255, 0);
  const cv::Mat& d = s[3].image;
  EXPECT_EQ(d.at<cv::Vec3b>(10, 16), red) << "the intersection's circle, radius 6";
  EXPECT_EQ(d.at<cv::Vec3b>(10, 13), red) << "its branch stroke east (azimuth 90)";
  EXPECT_EQ(d.at<cv::Vec3b>(7, 10), kGrey) << "no stroke north";
  EXPECT_EQ(d.at<cv::Vec3b>(18, 3), yellow) << "the centreline, scaled down";
  const cv::Mat& e = s[4].image;
  EXPECT_EQ(e.at<cv::Vec3b>(12, 2), yellow) << "graph branch pixels";
  EXPECT_EQ(e.at<cv::Vec3b>(15, 14), green) << "the bridge";
  const cv::Mat& f = s[5].image;
  EXPECT_EQ(f.at<cv::Vec3b>(18, 10), red) << "the spline node";
  EXPECT_EQ(f.at<cv::Vec3b>(18, 3), yellow);
}

TEST(StageImages, WrittenAsThePngsRendered) {
  raster::Image image;
  ExtractResult r;
  MakeResult(&image, &r);
  testing::TempDir tmp;
  WriteStageImages(tmp.path().string(), image, r);
  for (const StageImage& s : RenderStageImages(image, r)) {
    const cv::Mat read = cv::imread((tmp.path() / s.name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(read.empty()) << s.name;
    EXPECT_EQ(cv::norm(read, s.image, cv::NORM_INF), 0.0) << s.name;
  }
}

}  // namespace
}  // namespace survey::features

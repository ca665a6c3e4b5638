#include "survey/roads/runs.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <map>

#include "road_masks.h"

namespace survey::roads {
namespace {

// A road mask with specks of another non-zero value, foreground and
// background, and a few rows cut through so components touch the border.
cv::Mat Mask(uint64_t seed) {
  cv::Mat m = testing::RandomRoadMask(seed);
  cv::RNG rng(seed);
  for (int i = 0; i < 2000; ++i) m.at<uint8_t>(rng.uniform(0, m.rows), rng.uniform(0, m.cols)) = 7;
  for (int i = 0; i < 1000; ++i) m.at<uint8_t>(rng.uniform(0, m.rows), rng.uniform(0, m.cols)) = 0;
  m.row(rng.uniform(0, m.rows)).setTo(0);
  m.col(rng.uniform(0, m.cols)).setTo(0);
  return m;
}

// The labels of `c` painted into an image.
cv::Mat LabelImage(const RunComponents& c, cv::Size size) {
  cv::Mat out = cv::Mat::zeros(size, CV_32SC1);
  for (size_t k = 0; k < c.runs.size(); ++k) {
    const PixelRun& r = c.runs[k];
    for (int x = r.x_begin; x < r.x_end; ++x) out.at<int>(r.y, x) = c.label[k];
  }
  return out;
}

TEST(Runs, SamePartitionAsOpenCvInRasterOrder) {
  RunComponents c;  // reused across calls, as the filter does
  for (uint64_t seed : {1, 2, 3, 4, 5}) {
    const cv::Mat m = Mask(seed);
    for (bool foreground : {true, false}) {
      for (int connectivity : {4, 8}) {
        LabelRuns(m, foreground, connectivity, &c);
        const cv::Mat ours = LabelImage(c, m.size());
        cv::Mat reference;
        const int n = cv::connectedComponents(
            foreground ? m != 0 : m == 0, reference, connectivity, CV_32S, cv::CCL_WU);
        ASSERT_EQ(c.count, n - 1) << seed << foreground << connectivity;
        // A bijection between the labellings, with new labels met in raster
        // order as 1, 2, ...
        std::map<int, int> ours_of;
        int next = 1;
        for (int y = 0; y < m.rows; ++y) {
          for (int x = 0; x < m.cols; ++x) {
            const int a = ours.at<int>(y, x), b = reference.at<int>(y, x);
            ASSERT_EQ(a == 0, b == 0) << x << "," << y;
            if (a == 0) continue;
            auto [it, inserted] = ours_of.emplace(b, a);
            if (inserted) {
              EXPECT_EQ(a, next++);
            }
            ASSERT_EQ(it->second, a) << x << "," << y;
          }
        }
        ASSERT_EQ(c.row_begin.size(), static_cast<size_t>(m.rows) + 1);
        for (int y = 0; y < m.rows; ++y) {
          for (int k = c.row_begin[y]; k < c.row_begin[y + 1]; ++k) ASSERT_EQ(c.runs[k].y, y);
        }
      }
    }
  }
}

TEST(Runs, PaintSelectedComponents) {
  cv::Mat m = cv::Mat::zeros(5, 12, CV_8UC1);
  m(cv::Rect(1, 1, 3, 3)).setTo(255);
  m(cv::Rect(8, 0, 4, 5)).setTo(255);  // touches the right border
  RunComponents c;
  LabelRuns(m, true, 8, &c);
  ASSERT_EQ(c.count, 2);  // the rectangle first: its first row is row 0
  cv::Mat out = cv::Mat::zeros(m.size(), CV_8UC1);
  PaintRuns(c, {0, 1, 0}, 9, &out);
  EXPECT_EQ(cv::countNonZero(out), 20);
  EXPECT_EQ(out.at<uint8_t>(4, 11), 9);
  EXPECT_EQ(out.at<uint8_t>(2, 2), 0);
  LabelRuns(cv::Mat::zeros(3, 3, CV_8UC1), true, 4, &c);
  EXPECT_EQ(c.count, 0);
  EXPECT_TRUE(c.runs.empty());
}

}  // namespace
}  // namespace survey::roads

#include "survey/roads/runs.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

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

// Against OpenCV: the boxes of connectedComponentsWithStats, the central
// moments of cv::moments over each box (bit for bit), and the image-frame
// sums counted pixel by pixel.
TEST(Runs, MomentsEqualOpenCvAndPixelSums) {
  RunComponents c;
  for (uint64_t seed : {1, 2, 3}) {
    const cv::Mat m = Mask(seed);
    LabelRuns(m, true, 8, &c);
    const std::vector<RunMoments> moments = ComponentMoments(c);
    ASSERT_EQ(moments.size(), static_cast<size_t>(c.count) + 1);
    const cv::Mat labels = LabelImage(c, m.size());
    cv::Mat ref_labels, stats, centroids;
    cv::connectedComponentsWithStats(m != 0, ref_labels, stats, centroids, 8, CV_32S);
    for (int i = 1; i <= c.count; ++i) {
      const RunMoments& mo = moments[i];
      // The reference component of the same pixels: the one at a pixel of
      // the box's top row that is ours.
      const cv::Mat top = labels(cv::Rect(mo.box.x, mo.box.y, mo.box.width, 1));
      cv::Point at;
      cv::minMaxLoc(top == i, nullptr, nullptr, nullptr, &at);
      const int j = ref_labels.at<int>(mo.box.y, mo.box.x + at.x);
      EXPECT_EQ(mo.box,
                cv::Rect(stats.at<int>(j, cv::CC_STAT_LEFT),
                         stats.at<int>(j, cv::CC_STAT_TOP),
                         stats.at<int>(j, cv::CC_STAT_WIDTH),
                         stats.at<int>(j, cv::CC_STAT_HEIGHT)))
          << i;
      const cv::Moments ref = cv::moments(labels(mo.box) == i, true);
      double mu20, mu11, mu02;
      mo.Central(&mu20, &mu11, &mu02);
      EXPECT_EQ(static_cast<double>(mo.m00), ref.m00) << i;
      EXPECT_EQ(mu20, ref.mu20) << i;
      EXPECT_EQ(mu11, ref.mu11) << i;
      EXPECT_EQ(mu02, ref.mu02) << i;
      int64_t sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
      for (int y = mo.box.y; y < mo.box.y + mo.box.height; ++y) {
        for (int x = mo.box.x; x < mo.box.x + mo.box.width; ++x) {
          if (labels.at<int>(y, x) != i) continue;
          sx += x;
          sy += y;
          sxx += int64_t{x} * x;
          sxy += int64_t{x} * y;
          syy += int64_t{y} * y;
        }
      }
      EXPECT_EQ(mo.SumX(), sx) << i;
      EXPECT_EQ(mo.SumY(), sy) << i;
      EXPECT_EQ(mo.SumXX(), sxx) << i;
      EXPECT_EQ(mo.SumXY(), sxy) << i;
      EXPECT_EQ(mo.SumYY(), syy) << i;
    }
  }
}

// Against dilating the other mask by the square and testing each pixel.
TEST(Runs, ComponentsNearEqualsSquareDilation) {
  RunComponents c, others;
  for (uint64_t seed : {1, 2, 3}) {
    const cv::Mat m = Mask(seed);
    LabelRuns(m, true, 8, &c);
    cv::Mat water = cv::Mat::zeros(m.size(), CV_8UC1);
    cv::RNG rng(seed + 100);
    for (int i = 0; i < 12; ++i) {
      cv::circle(water,
                 {rng.uniform(0, m.cols), rng.uniform(0, m.rows)},
                 rng.uniform(1, 15),
                 cv::Scalar(255),
                 cv::FILLED);
    }
    water.setTo(0, m);  // water and road are different classes
    LabelRuns(water, true, 4, &others);
    const cv::Mat labels = LabelImage(c, m.size());
    for (int radius : {0, 1, 3, 8}) {
      const std::vector<uint8_t> near = ComponentsNear(c, others, radius);
      cv::Mat grown;
      cv::dilate(water, grown, cv::Mat::ones(2 * radius + 1, 2 * radius + 1, CV_8UC1));
      std::vector<uint8_t> reference(c.count + 1, 0);
      for (int y = 0; y < m.rows; ++y) {
        for (int x = 0; x < m.cols; ++x) {
          if (grown.at<uint8_t>(y, x)) reference[labels.at<int>(y, x)] = 1;
        }
      }
      reference[0] = 0;
      EXPECT_EQ(near, reference) << seed << " " << radius;
      if (radius > 0) {
        EXPECT_GT(std::count(near.begin(), near.end(), 1), 0) << seed << " " << radius;
      }
      EXPECT_LT(std::count(near.begin(), near.end(), 1), c.count) << seed << " " << radius;
    }
  }
  LabelRuns(cv::Mat::zeros(5, 5, CV_8UC1), true, 4, &others);
  EXPECT_EQ(ComponentsNear(c, others, 3), std::vector<uint8_t>(c.count + 1, 0));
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

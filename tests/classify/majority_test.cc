// The 3x3 majority filter (classifier.h) against a plain vote count: random
// label images with 2, 3, 12 and 256 distinct codes (few codes give many
// neighbourhoods of exactly 5 of 9), blocky ones (long runs that take the
// 4-neighbour shortcut), widths under, at and over the 32-pixel blocks.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "survey/classify/classifier.h"

#include "mat_support.h"

namespace survey::classify {
namespace {

// Interior pixels take the code held by at least 5 of their 3x3
// neighbourhood, if any; the border rows and columns keep theirs.
cv::Mat ReferenceMajority(const cv::Mat& in) {
  cv::Mat out = in.clone();
  for (int y = 1; y + 1 < in.rows; ++y) {
    for (int x = 1; x + 1 < in.cols; ++x) {
      for (int code = 0; code < 256; ++code) {
        int count = 0;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) count += in.at<uint8_t>(y + dy, x + dx) == code;
        }
        if (count >= 5) out.at<uint8_t>(y, x) = static_cast<uint8_t>(code);
      }
    }
  }
  return out;
}

TEST(MajorityFilter3x3, EqualsAPlainVoteCount) {
  cv::RNG rng(7);
  int compared = 0, changed = 0;
  for (int w : {1, 2, 3, 20, 33, 34, 35, 64, 65, 97, 130}) {
    for (int codes : {2, 3, 12, 256}) {
      for (bool blocky : {false, true}) {
        cv::Mat labels(23, w, CV_8UC1);
        rng.fill(labels, cv::RNG::UNIFORM, 0, codes);
        if (blocky) {
          // Runs of 1-40 pixels of one code, with random flecks.
          cv::Mat coarse(23, (w + 39) / 40 + 1, CV_8UC1);
          rng.fill(coarse, cv::RNG::UNIFORM, 0, codes);
          cv::resize(coarse, coarse, labels.size(), 0, 0, cv::INTER_NEAREST);
          cv::Mat flecks(labels.size(), CV_8UC1);
          rng.fill(flecks, cv::RNG::UNIFORM, 0, 10);
          labels.copyTo(coarse, flecks == 0);
          labels = coarse;
        }
        const cv::Mat expected = ReferenceMajority(labels);
        cv::Mat got = labels.clone(), scratch;
        MajorityFilter3x3(&got, &scratch);
        EXPECT_TRUE(testing::BitIdentical(got, expected))
            << "width " << w << " codes " << codes << " blocky " << blocky;
        changed += cv::countNonZero(expected != labels);
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 88);
  EXPECT_GT(changed, 1000);  // the votes were exercised, not only the shortcut
}

}  // namespace
}  // namespace survey::classify

#include "survey/roads/distance.h"

#include <algorithm>
#include <climits>
#include <cstdint>
#include <vector>

#include "survey/util/error.h"

#include "scan.h"

namespace survey::roads {

void ChamferDistance(const cv::Mat& mask, cv::Mat* distance) {
  SURVEY_CHECK(distance != nullptr && mask.type() == CV_8UC1);
  const int w = mask.cols, h = mask.rows;
  distance->create(mask.size(), CV_32FC1);
  if (mask.empty()) return;
  // OpenCV's constants: 0.955f and 1.3693f rounded to 16.16, a border of
  // INT_MAX, results clamped to INT_MAX >> 2.
  constexpr int kShift = 16;
  const uint32_t hv = static_cast<uint32_t>(cvRound(0.955f * (1 << kShift)));
  const uint32_t diag = static_cast<uint32_t>(cvRound(1.3693f * (1 << kShift)));
  constexpr uint32_t kBorder = INT_MAX;
  constexpr uint32_t kMax = INT_MAX >> 2;
  const float scale = 1.f / (1 << kShift);
  // Rows of w + 2 with a border column either side, a border row above and
  // below.
  const int step = w + 2;
  thread_local std::vector<uint32_t> temp;
  temp.resize(static_cast<size_t>(step) * (h + 2));
  std::fill(temp.begin(), temp.begin() + step, kBorder);
  std::fill(temp.end() - step, temp.end(), kBorder);

  for (int y = 0; y < h; ++y) {
    const uint8_t* s = mask.ptr<uint8_t>(y);
    uint32_t* t = temp.data() + static_cast<size_t>(y + 1) * step + 1;
    t[-1] = t[w] = kBorder;
    for (int x = 0; x < w;) {
      const int b = FirstNonZero(s, x, w);
      std::fill(t + x, t + b, 0u);
      const int e = FirstZero(s, b, w);
      for (int j = b; j < e; ++j) {
        uint32_t t0 = t[j - step - 1] + diag;
        t0 = std::min(t0, t[j - step] + hv);
        t0 = std::min(t0, t[j - step + 1] + diag);
        t0 = std::min(t0, t[j - 1] + hv);
        t[j] = t0;
      }
      x = e;
    }
  }
  for (int y = h - 1; y >= 0; --y) {
    const uint8_t* s = mask.ptr<uint8_t>(y);
    uint32_t* t = temp.data() + static_cast<size_t>(y + 1) * step + 1;
    float* d = distance->ptr<float>(y);
    // Runs in increasing order; within a run the recurrence goes right to
    // left, and a run reads only the row below and itself.
    for (int x = 0; x < w;) {
      const int b = FirstNonZero(s, x, w);
      std::fill(d + x, d + b, 0.0f);
      const int e = FirstZero(s, b, w);
      for (int j = e - 1; j >= b; --j) {
        uint32_t t0 = t[j];
        if (t0 > hv) {
          t0 = std::min(t0, t[j + step + 1] + diag);
          t0 = std::min(t0, t[j + step] + hv);
          t0 = std::min(t0, t[j + step - 1] + diag);
          t0 = std::min(t0, t[j + 1] + hv);
          t[j] = t0;
        }
        t0 = std::min(t0, kMax);
        d[j] = static_cast<float>(t0 * scale);
      }
      x = e;
    }
  }
}

}  // namespace survey::roads

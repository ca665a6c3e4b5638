#include "survey/roads/thinning.h"

#include <array>
#include <vector>

#include "survey/util/error.h"

namespace survey::roads {
namespace {

// Bit i of the neighbourhood code is P(i + 2): P2 (N) = bit 0, ..., P9 (NW) = bit 7.
struct Tables {
  std::array<uint8_t, 256> erase[2];
  Tables() {
    for (int code = 0; code < 256; ++code) {
      int p[10];
      for (int i = 0; i < 8; ++i) p[i + 2] = (code >> i) & 1;
      int b = 0;
      for (int i = 2; i <= 9; ++i) b += p[i];
      int a = 0;
      for (int i = 2; i <= 9; ++i) a += (p[i] == 0 && p[i == 9 ? 2 : i + 1] == 1);
      const bool common = b >= 2 && b <= 6 && a == 1;
      erase[0][code] = common && p[2] * p[4] * p[6] == 0 && p[4] * p[6] * p[8] == 0;
      erase[1][code] = common && p[2] * p[4] * p[8] == 0 && p[2] * p[6] * p[8] == 0;
    }
  }
};

const Tables& GetTables() {
  static const Tables tables;
  return tables;
}

}  // namespace

cv::Mat Thin(const cv::Mat& mask) {
  SURVEY_CHECK(mask.type() == CV_8UC1);
  const int w = mask.cols, h = mask.rows;
  const int stride = w + 2;
  // Padded 0/1 image.
  std::vector<uint8_t> img(static_cast<size_t>(stride) * (h + 2), 0);
  std::vector<uint8_t> queued(img.size(), 0);
  std::vector<int> candidates, next, erase;
  for (int y = 0; y < h; ++y) {
    const uint8_t* m = mask.ptr<uint8_t>(y);
    uint8_t* row = img.data() + static_cast<size_t>(y + 1) * stride + 1;
    for (int x = 0; x < w; ++x) row[x] = m[x] != 0;
  }
  const Tables& tables = GetTables();
  // The neighbourhood code of pixel i (bit k is P(k + 2), see Tables).
  auto code_of = [&img, stride](int i) {
    const uint8_t* p = img.data() + i;
    return p[-stride] | p[-stride + 1] << 1 | p[1] << 2 | p[stride + 1] << 3 | p[stride] << 4 |
           p[stride - 1] << 5 | p[-1] << 6 | p[-stride - 1] << 7;
  };
  // Initial candidates: foreground pixels with a background 4-neighbour or
  // 8-neighbour (interior pixels have B = 8 and can never be erased).
  for (int y = 1; y <= h; ++y) {
    for (int x = 1; x <= w; ++x) {
      const int i = y * stride + x;
      if (img[i] && code_of(i) != 0xff) {
        candidates.push_back(i);
        queued[i] = 1;
      }
    }
  }
  bool changed = true;
  while (changed) {
    changed = false;
    for (int sub = 0; sub < 2; ++sub) {
      erase.clear();
      for (int i : candidates) {
        if (img[i] && tables.erase[sub][code_of(i)]) erase.push_back(i);
      }
      if (erase.empty()) continue;
      changed = true;
      for (int i : erase) img[i] = 0;
      // Next candidates: surviving candidates plus foreground neighbours of
      // erased pixels.
      next.clear();
      for (int i : candidates) {
        if (img[i]) {
          next.push_back(i);
        } else {
          queued[i] = 0;
        }
      }
      for (int i : erase) {
        for (int j : {i - stride - 1,
                      i - stride,
                      i - stride + 1,
                      i - 1,
                      i + 1,
                      i + stride - 1,
                      i + stride,
                      i + stride + 1}) {
          if (img[j] && !queued[j]) {
            queued[j] = 1;
            next.push_back(j);
          }
        }
      }
      candidates.swap(next);
    }
  }
  cv::Mat out(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = img.data() + static_cast<size_t>(y + 1) * stride + 1;
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) o[x] = row[x] ? 255 : 0;
  }
  return out;
}

}  // namespace survey::roads

#include "survey/roads/thinning.h"

#include <cstring>
#include <utility>
#include <vector>

#include "survey/util/error.h"

#include "bits.h"

namespace survey::roads {
namespace {

// Of eight bit-planes: the bits set in at least one.
inline uint64_t AtLeastOne(const uint64_t* v) {
  return v[0] | v[1] | v[2] | v[3] | v[4] | v[5] | v[6] | v[7];
}

// Of eight bit-planes: the bits set in at least two (pairwise, then across
// the halves).
inline uint64_t AtLeastTwo(const uint64_t* v) {
  const uint64_t one01 = v[0] | v[1], two01 = v[0] & v[1];
  const uint64_t one23 = v[2] | v[3], two23 = v[2] & v[3];
  const uint64_t one45 = v[4] | v[5], two45 = v[4] & v[5];
  const uint64_t one67 = v[6] | v[7], two67 = v[6] & v[7];
  const uint64_t one03 = one01 | one23, two03 = two01 | two23 | (one01 & one23);
  const uint64_t one47 = one45 | one67, two47 = two45 | two67 | (one45 & one67);
  return two03 | two47 | (one03 & one47);
}

}  // namespace

cv::Mat Thin(const cv::Mat& mask) {
  SURVEY_CHECK(mask.type() == CV_8UC1);
  const int w = mask.cols, h = mask.rows;
  // 64 pixels per word, a zero word either side of each row and a zero row
  // above and below.
  const int words = (w + 63) / 64 + 2;
  const int rows = h + 2;
  std::vector<uint64_t> img(static_cast<size_t>(words) * rows, 0);
  for (int y = 0; y < h; ++y) {
    const uint8_t* m = mask.ptr<uint8_t>(y);
    uint64_t* row = img.data() + static_cast<size_t>(y + 1) * words + 1;
    int x = 0;
    for (; x + 16 <= w; x += 16) row[x >> 6] |= uint64_t{PackBytes16(m + x)} << (x & 63);
    for (; x < w; ++x) row[x >> 6] |= static_cast<uint64_t>(m[x] != 0) << (x & 63);
  }
  // Words whose pixels may change at the next sub-iteration of each kind.
  std::vector<uint8_t> pending_flag(img.size(), 0);
  std::vector<int> pending[2], current;
  for (size_t i = 0; i < img.size(); ++i) {
    if (img[i]) {
      pending_flag[i] = 3;
      pending[0].push_back(static_cast<int>(i));
      pending[1].push_back(static_cast<int>(i));
    }
  }
  std::vector<std::pair<int, uint64_t>> erase;
  auto mark = [&](int i) {
    if (pending_flag[i] == 3) return;
    for (int s = 0; s < 2; ++s) {
      if (!(pending_flag[i] & (1 << s))) pending[s].push_back(i);
    }
    pending_flag[i] = 3;
  };
  for (int sub = 0; !pending[0].empty() || !pending[1].empty(); sub ^= 1) {
    current.swap(pending[sub]);
    pending[sub].clear();
    erase.clear();
    for (int i : current) {
      pending_flag[i] &= ~(1 << sub);
      const uint64_t c = img[i];
      if (!c) continue;
      const uint64_t* u = &img[i - words];
      const uint64_t* d = &img[i + words];
      // Straight-line, in registers: as loops over arrays, GCC -O2 kept the
      // planes on the stack.
      const uint64_t p2 = u[0];                           // N
      const uint64_t p3 = (u[0] >> 1) | (u[1] << 63);     // NE
      const uint64_t p4 = (c >> 1) | (img[i + 1] << 63);  // E
      const uint64_t p5 = (d[0] >> 1) | (d[1] << 63);     // SE
      const uint64_t p6 = d[0];                           // S
      const uint64_t p7 = (d[0] << 1) | (d[-1] >> 63);    // SW
      const uint64_t p8 = (c << 1) | (img[i - 1] >> 63);  // W
      const uint64_t p9 = (u[0] << 1) | (u[-1] >> 63);    // NW
      // A == 1: exactly one 0 -> 1 transition around the ring.
      const uint64_t t[8] = {
          ~p2 & p3, ~p3 & p4, ~p4 & p5, ~p5 & p6, ~p6 & p7, ~p7 & p8, ~p8 & p9, ~p9 & p2};
      const uint64_t a = AtLeastOne(t) & ~AtLeastTwo(t);
      // With A == 1 the set neighbours are one arc of the ring, so B >= 2
      // exactly when two adjacent ones are set and B <= 6 when two adjacent
      // ones are clear.
      const uint64_t b_min = (p2 & p3) | (p3 & p4) | (p4 & p5) | (p5 & p6) | (p6 & p7) | (p7 & p8) |
                             (p8 & p9) | (p9 & p2);
      const uint64_t b_max = ~((p2 | p3) & (p3 | p4) & (p4 | p5) & (p5 | p6) & (p6 | p7) &
                               (p7 | p8) & (p8 | p9) & (p9 | p2));
      const uint64_t side = sub == 0 ? ~(p4 & p6 & (p2 | p8)) : ~(p2 & p8 & (p4 | p6));
      const uint64_t e = c & a & b_min & b_max & side;
      if (e) erase.emplace_back(i, e);
    }
    for (const auto& [i, e] : erase) img[i] &= ~e;
    for (const auto& [i, e] : erase) {
      for (int j : {i - words, i, i + words}) {
        mark(j);
        if (e & 1) mark(j - 1);
        if (e >> 63) mark(j + 1);
      }
    }
  }
  cv::Mat out(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const uint64_t* row = img.data() + static_cast<size_t>(y + 1) * words + 1;
    uint8_t* o = out.ptr<uint8_t>(y);
    int x = 0;
    for (; x + 16 <= w; x += 16) UnpackBits16((row[x >> 6] >> (x & 63)) & 0xffff, o + x);
    for (; x < w; ++x) o[x] = (row[x >> 6] >> (x & 63)) & 1 ? 255 : 0;
  }
  return out;
}

}  // namespace survey::roads

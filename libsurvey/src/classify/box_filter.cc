#include "survey/classify/box_filter.h"

#include <opencv2/imgproc.hpp>

#include <cstring>
#include <vector>

#include "survey/util/error.h"
#include "survey/util/isa.h"

namespace survey::classify {
namespace {

// Four or eight lanes (GCC/Clang vector extensions): the same IEEE
// operations per lane as one column at a time (additions, conversions and
// one product, no fusable multiply-add), so every version rounds alike.
typedef double V4d __attribute__((vector_size(32)));
typedef float V4f __attribute__((vector_size(16)));
typedef double V8d __attribute__((vector_size(64)));
typedef float V8f __attribute__((vector_size(32)));

// RowSums for k = 3 or 5 over columns [i, w) in whole vectors VD; returns
// where they stop.
template <typename VD, typename VF>
inline __attribute__((always_inline)) int RowSumsBlocks(
    const float* s, int i, int w, int k, double* d) {
  constexpr int kLanes = sizeof(VF) / sizeof(float);
  for (; i + kLanes <= w; i += kLanes) {
    VF v;
    std::memcpy(&v, s + i, sizeof(v));
    VD t = __builtin_convertvector(v, VD);
    for (int j = 1; j < k; ++j) {
      std::memcpy(&v, s + i + j, sizeof(v));
      t += __builtin_convertvector(v, VD);
    }
    std::memcpy(d + i, &t, sizeof(t));
  }
  return i;
}

// Sums of k consecutive pixels of the padded row `s` (w + k - 1 values), in
// OpenCV's order of additions; eight lanes at a time when kWide.
template <bool kWide>
inline __attribute__((always_inline)) void RowSumsT(const float* s, int w, int k, double* d) {
  if (k == 3 || k == 5) {
    // Written out, left to right: ((s0 + s1) + s2) + ...
    int i = 0;
    if constexpr (kWide) i = RowSumsBlocks<V8d, V8f>(s, i, w, k, d);
    i = RowSumsBlocks<V4d, V4f>(s, i, w, k, d);
    for (; i < w; ++i) {
      double t = s[i];
      for (int j = 1; j < k; ++j) t += static_cast<double>(s[i + j]);
      d[i] = t;
    }
  } else {
    double t = 0.0;
    for (int j = 0; j < k; ++j) t += static_cast<double>(s[j]);
    d[0] = t;
    for (int j = 0; j + 1 < w; ++j) {
      t += static_cast<double>(s[j + k]) - static_cast<double>(s[j]);
      d[j + 1] = t;
    }
  }
}

// SlideColumnSumsT over columns [i, w) in whole vectors VD; returns where
// they stop.
template <typename VD, typename VF>
inline __attribute__((always_inline)) int SlideBlocks(
    const double* plus, const double* minus, double scale, int i, int w, double* sum, float* out) {
  constexpr int kLanes = sizeof(VF) / sizeof(float);
  for (; i + kLanes <= w; i += kLanes) {
    VD s0, p, m;
    std::memcpy(&s0, sum + i, sizeof(s0));
    std::memcpy(&p, plus + i, sizeof(p));
    std::memcpy(&m, minus + i, sizeof(m));
    s0 += p;
    const VF o = __builtin_convertvector(s0 * scale, VF);
    std::memcpy(out + i, &o, sizeof(o));
    s0 -= m;
    std::memcpy(sum + i, &s0, sizeof(s0));
  }
  return i;
}

// One output row: out = (sum + plus) * scale, then sum -= minus (OpenCV's
// order); eight lanes at a time when kWide.
template <bool kWide>
inline __attribute__((always_inline)) void SlideColumnSumsT(
    const double* plus, const double* minus, double scale, int w, double* sum, float* out) {
  int i = 0;
  if constexpr (kWide) i = SlideBlocks<V8d, V8f>(plus, minus, scale, i, w, sum, out);
  i = SlideBlocks<V4d, V4f>(plus, minus, scale, i, w, sum, out);
  for (; i < w; ++i) {
    const double s0 = sum[i] + plus[i];
    out[i] = static_cast<float>(s0 * scale);
    sum[i] = s0 - minus[i];
  }
}

// Versions for AVX-512 (eight lanes), AVX2 and baseline (four), chosen by
// ActiveIsa().
#if SURVEY_X86_64
SURVEY_TARGET_AVX512 void RowSumsAvx512(const float* s, int w, int k, double* d) {
  RowSumsT<true>(s, w, k, d);
}
SURVEY_TARGET_AVX2 void RowSumsAvx2(const float* s, int w, int k, double* d) {
  RowSumsT<false>(s, w, k, d);
}
SURVEY_TARGET_AVX512 void SlideColumnSumsAvx512(
    const double* plus, const double* minus, double scale, int w, double* sum, float* out) {
  SlideColumnSumsT<true>(plus, minus, scale, w, sum, out);
}
SURVEY_TARGET_AVX2 void SlideColumnSumsAvx2(
    const double* plus, const double* minus, double scale, int w, double* sum, float* out) {
  SlideColumnSumsT<false>(plus, minus, scale, w, sum, out);
}
#endif
void RowSumsBaseline(const float* s, int w, int k, double* d) { RowSumsT<false>(s, w, k, d); }
void SlideColumnSumsBaseline(
    const double* plus, const double* minus, double scale, int w, double* sum, float* out) {
  SlideColumnSumsT<false>(plus, minus, scale, w, sum, out);
}

void RowSums(const float* s, int w, int k, double* d) { SURVEY_ISA_PICK(RowSums)(s, w, k, d); }
void SlideColumnSums(
    const double* plus, const double* minus, double scale, int w, double* sum, float* out) {
  SURVEY_ISA_PICK(SlideColumnSums)(plus, minus, scale, w, sum, out);
}

}  // namespace

void BoxFilterReflect(const cv::Mat& src, int ksize, cv::Mat* dst) {
  SURVEY_CHECK(src.type() == CV_32FC1 && !src.empty());
  SURVEY_CHECK(dst != nullptr && dst->data != src.data) << "the box filter is not in place";
  SURVEY_CHECK(ksize >= 3 && ksize % 2 == 1) << "box filter size " << ksize;
  const int w = src.cols, h = src.rows, r = ksize / 2;
  if (w < ksize || h < ksize) {
    cv::boxFilter(
        src, *dst, CV_32F, cv::Size(ksize, ksize), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
    return;
  }
  const double scale = 1.0 / (ksize * ksize);
  dst->create(h, w, CV_32FC1);
  // The row sums of the last ksize rows (row y in slot (y + r) % ksize), the
  // running column sums, and one source row padded by reflection.
  thread_local std::vector<double> ring, sum;
  thread_local std::vector<float> padded;
  ring.resize(static_cast<size_t>(ksize) * w);
  sum.assign(w, 0.0);
  padded.resize(w + 2 * r);
  auto row_sums = [&](int y, double* d) {
    const float* s = src.ptr<float>(cv::borderInterpolate(y, h, cv::BORDER_REFLECT));
    for (int i = 0; i < r; ++i) {
      padded[i] = s[cv::borderInterpolate(i - r, w, cv::BORDER_REFLECT)];
      padded[r + w + i] = s[cv::borderInterpolate(w + i, w, cv::BORDER_REFLECT)];
    }
    std::memcpy(padded.data() + r, s, w * sizeof(float));
    RowSums(padded.data(), w, ksize, d);
  };
  auto slot = [&](int y) { return ring.data() + static_cast<size_t>((y + r) % ksize) * w; };
  // The column sums start over rows -r .. r - 1, added in order.
  for (int y = -r; y < r; ++y) {
    double* d = slot(y);
    row_sums(y, d);
    for (int i = 0; i < w; ++i) sum[i] += d[i];
  }
  // Output row y: add row y + r, scale, subtract row y - r (in the slot row
  // y + r + 1 takes next).
  for (int y = 0; y < h; ++y) {
    double* plus = slot(y + r);
    row_sums(y + r, plus);
    const double* minus = slot(y - r);
    SlideColumnSums(plus, minus, scale, w, sum.data(), dst->ptr<float>(y));
  }
}

}  // namespace survey::classify

#include "survey/classify/features.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "survey/classify/box_filter.h"
#include "survey/util/angles.h"
#include "survey/util/error.h"
#include "survey/util/isa.h"

namespace survey::classify {
namespace {

using GaborScratch = FeatureExtractor::GaborScratch;

constexpr int kMaxFeatures = 16;
// Local variance window, pixels: integer window sums of squares stay exact
// in 32 bits (255^2 * 255^2 < 2^32).
constexpr int kMaxWindow = 255;

std::string WavelengthName(double w) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "gabor_%gm", w);
  return buf;
}

// log(1 + x) in place for a CV_32F matrix.
void Log1p(cv::Mat& m) {
  m += 1.0f;
  cv::log(m, m);
}

// GCC vector extensions (see classifier.cc); the helpers are always inlined.
typedef float V8f __attribute__((vector_size(32)));
typedef int V8i __attribute__((vector_size(32)));
typedef float V16f __attribute__((vector_size(64)));

// Cube root for t > 0 by exponent division and one Halley step (relative
// error under 3e-5 on [1e-3, 2], i.e. under 0.01 in L and 0.03 in a and b):
// vectorises, unlike std::cbrt.
inline __attribute__((always_inline)) V8f Cbrt(V8f t) {
  V8i i;
  std::memcpy(&i, &t, sizeof(i));
  i = i / 3 + 709921077;
  V8f y;
  std::memcpy(&y, &i, sizeof(y));
  y = (2.0f * y + t / (y * y)) * (1.0f / 3.0f);
  y = (2.0f * y + t / (y * y)) * (1.0f / 3.0f);
  return y;
}

// CIE f(t) of the Lab definition.
inline __attribute__((always_inline)) V8f LabF(V8f t) {
  const V8f cube = Cbrt(t + 1e-12f);
  const V8f linear = 7.787f * t + 16.0f / 116.0f;
  return t > 0.008856f ? cube : linear;
}

// min(255, v + 0.5) truncated to 8 bits, for v >= 0 (L), eight at a time.
inline __attribute__((always_inline)) void RoundToU8(const float* v, int n, uint8_t* out) {
  int x = 0;
  for (; x + 8 <= n; x += 8) {
    V8f t;
    std::memcpy(&t, v + x, sizeof(t));
    t += 0.5f;
    t = t < 255.0f ? t : V8f{} + 255.0f;
    const V8i i = __builtin_convertvector(t, V8i);
    for (int k = 0; k < 8; ++k) out[x + k] = static_cast<uint8_t>(i[k]);
  }
  for (; x < n; ++x) out[x] = static_cast<uint8_t>(std::min(255.0f, v[x] + 0.5f));
}

struct SrgbTable {
  float linear[256];
  SrgbTable() {
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      linear[i] = static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
  }
};

// One row of 8-bit BGR (sRGB, D65) to CIELab with OpenCV's 8-bit scaling
// (L * 255 / 100, a + 128, b + 128) as floats; kAb false computes L only (pa,
// pb unused). Small tables only (1 KB), so it stays fast when the rest of the
// pipeline has flushed the caches, which OpenCV's 200 KB Lab table does not.
template <bool kAb>
inline __attribute__((always_inline)) void BgrRowToLabT(
    const uint8_t* bgr, int n, const float* lin, float* pl, float* pa, float* pb) {
  int x = 0;
  for (; x + 8 <= n; x += 8) {
    float rr[8], gg[8], bb[8];
    for (int k = 0; k < 8; ++k) {
      bb[k] = lin[bgr[3 * (x + k)]];
      gg[k] = lin[bgr[3 * (x + k) + 1]];
      rr[k] = lin[bgr[3 * (x + k) + 2]];
    }
    V8f r, g, b;
    std::memcpy(&r, rr, sizeof(r));
    std::memcpy(&g, gg, sizeof(g));
    std::memcpy(&b, bb, sizeof(b));
    const V8f fy = LabF(0.212671f * r + 0.715160f * g + 0.072169f * b);
    const V8f l = (116.0f * fy - 16.0f) * (255.0f / 100.0f);
    std::memcpy(pl + x, &l, sizeof(l));
    if constexpr (kAb) {
      const V8f fx = LabF((0.412453f * r + 0.357580f * g + 0.180423f * b) * (1.0f / 0.950456f));
      const V8f fz = LabF((0.019334f * r + 0.119193f * g + 0.950227f * b) * (1.0f / 1.088754f));
      const V8f la = 500.0f * (fx - fy) + 128.0f;
      const V8f lb = 200.0f * (fy - fz) + 128.0f;
      std::memcpy(pa + x, &la, sizeof(la));
      std::memcpy(pb + x, &lb, sizeof(lb));
    }
  }
  for (; x < n; ++x) {
    const float b = lin[bgr[3 * x]], g = lin[bgr[3 * x + 1]], r = lin[bgr[3 * x + 2]];
    auto f = [](float t) { return t > 0.008856f ? std::cbrt(t) : 7.787f * t + 16.0f / 116.0f; };
    const float fy = f(0.212671f * r + 0.715160f * g + 0.072169f * b);
    pl[x] = (116.0f * fy - 16.0f) * (255.0f / 100.0f);
    if constexpr (kAb) {
      const float fx = f((0.412453f * r + 0.357580f * g + 0.180423f * b) / 0.950456f);
      const float fz = f((0.019334f * r + 0.119193f * g + 0.950227f * b) / 1.088754f);
      pa[x] = 500.0f * (fx - fy) + 128.0f;
      pb[x] = 200.0f * (fy - fz) + 128.0f;
    }
  }
}

// BgrRowToLabT for the whole of Lab, plus L rounded to 8 bits unless l8 is null.
SURVEY_X86_64_CLONES void BgrRowToLab(
    const uint8_t* bgr, int n, const float* lin, float* pl, float* pa, float* pb, uint8_t* l8) {
  BgrRowToLabT<true>(bgr, n, lin, pl, pa, pb);
  if (l8) RoundToU8(pl, n, l8);
}

// L only (the first pass needs 8-bit L for the texture features; a and b
// come later, row by row); pl receives the float L.
SURVEY_X86_64_CLONES void BgrRowToL8(
    const uint8_t* bgr, int n, const float* lin, float* pl, uint8_t* l8) {
  BgrRowToLabT<false>(bgr, n, lin, pl, nullptr, nullptr);
  RoundToU8(pl, n, l8);
}

// Natural log of x >= 1 (finite), in place: Cephes' logf (relative error
// about 1e-7), which vectorises, unlike std::log.
SURVEY_X86_64_CLONES void LogRow(float* v, int n) {
  int x = 0;
  const auto log8 = [](V8f t) {
    V8i bits;
    std::memcpy(&bits, &t, sizeof(bits));
    V8i e = ((bits >> 23) & 0xff) - 126;
    bits = (bits & 0x807fffff) | 0x3f000000;  // mantissa in [0.5, 1)
    V8f m;
    std::memcpy(&m, &bits, sizeof(m));
    const V8i small = m < 0.707106781186547524f;
    e = small ? e - 1 : e;
    m = small ? m + m - 1.0f : m - 1.0f;
    const V8f z = m * m;
    V8f y = 7.0376836292e-2f * m - 1.1514610310e-1f;
    y = y * m + 1.1676998740e-1f;
    y = y * m - 1.2420140846e-1f;
    y = y * m + 1.4249322787e-1f;
    y = y * m - 1.6668057665e-1f;
    y = y * m + 2.0000714765e-1f;
    y = y * m - 2.4999993993e-1f;
    y = y * m + 3.3333331174e-1f;
    y = y * m * z;
    V8f ef = __builtin_convertvector(e, V8f);
    y += -2.12194440e-4f * ef;
    y += -0.5f * z;
    return m + y + 0.693359375f * ef;
  };
  for (; x + 8 <= n; x += 8) {
    V8f t;
    std::memcpy(&t, v + x, sizeof(t));
    t = log8(t);
    std::memcpy(v + x, &t, sizeof(t));
  }
  if (x < n) {
    V8f t = V8f{} + 1.0f;
    for (int k = 0; x + k < n; ++k) t[k] = v[x + k];
    t = log8(t);
    for (int k = 0; x + k < n; ++k) v[x + k] = t[k];
  }
}

// Column sums of the local variance (header) over the window's rows of 8-bit
// L: s[x] = sum_t L_t[x], s2[x] = sum_t L_t[x]^2, for t in [0, win). Exact in
// integers for win <= kMaxWindow.
SURVEY_X86_64_CLONES void ColumnSums(
    const uint8_t* const* rows, int win, int w, uint32_t* __restrict s, uint32_t* __restrict s2) {
  for (int x = 0; x < w; ++x) {
    s[x] = 0;
    s2[x] = 0;
  }
  for (int t = 0; t < win; ++t) {
    const uint8_t* __restrict p = rows[t];
    for (int x = 0; x < w; ++x) {
      const uint32_t v = p[x];
      s[x] += v;
      s2[x] += v * v;
    }
  }
}

// Slides the column sums one row down: adds row `in`, removes row `out`.
SURVEY_X86_64_CLONES void SlideColumnSums(const uint8_t* __restrict in,
                                          const uint8_t* __restrict out,
                                          int w,
                                          uint32_t* __restrict s,
                                          uint32_t* __restrict s2) {
  for (int x = 0; x < w; ++x) {
    const uint32_t a = in[x], b = out[x];
    s[x] += a - b;
    s2[x] += a * a - b * b;
  }
}

// One row of the local variance from column sums s, s2 of w + win - 1 entries
// (columns reflected at both ends): window sums go to a, b (w entries) and
// var = max(E[L^2] - E[L]^2, 0) + 1.
SURVEY_X86_64_CLONES void LocalVarianceRow(const uint32_t* __restrict s,
                                           const uint32_t* __restrict s2,
                                           int win,
                                           int w,
                                           uint32_t* __restrict a,
                                           uint32_t* __restrict b,
                                           float* __restrict var) {
  for (int x = 0; x < w; ++x) {
    a[x] = s[x];
    b[x] = s2[x];
  }
  for (int t = 1; t < win; ++t) {
    for (int x = 0; x < w; ++x) {
      a[x] += s[x + t];
      b[x] += s2[x + t];
    }
  }
  const float inv_n = 1.0f / static_cast<float>(win * win);
  for (int x = 0; x < w; ++x) {
    const float m = static_cast<float>(a[x]) * inv_n;
    const float m2 = static_cast<float>(b[x]) * inv_n;
    var[x] = std::max(m2 - m * m, 0.0f) + 1.0f;
  }
}

// WidenRow for an integer widening factor F, where destination column F j + k
// (away from the ends) reads columns j + offset[k] and the next with the
// weights of column F + k: the same arithmetic without the gather, so it
// vectorises.
template <int F>
inline __attribute__((always_inline)) void WidenRowByT(const float* __restrict src,
                                                       int ws,
                                                       const int* __restrict x0,
                                                       const float* __restrict fx,
                                                       int w,
                                                       float* __restrict dst) {
  int offset[F];
  float fa[F], fb[F];
  for (int k = 0; k < F; ++k) {
    offset[k] = x0[F + k] - 1;
    fb[k] = fx[F + k];
    fa[k] = 1.0f - fb[k];
  }
  auto generic = [&](int x) {
    const int sx = x0[x];
    const int sx1 = std::min(sx + 1, ws - 1);
    dst[x] = src[sx] * (1.0f - fx[x]) + src[sx1] * fx[x];
  };
  for (int x = 0; x < F; ++x) generic(x);
  for (int j = 1; j + 1 < ws; ++j) {
    for (int k = 0; k < F; ++k) {
      dst[F * j + k] = src[j + offset[k]] * fa[k] + src[j + offset[k] + 1] * fb[k];
    }
  }
  for (int x = F * std::max(1, ws - 1); x < w; ++x) generic(x);
}

// dst[x] = (1 - fx[x]) src[x0[x]] + fx[x] src[x0[x] + 1] (the last column
// clamped). `factor` 2 or 4: the sources repeat with that period away from
// the ends (WidenRowByT); 0: any sources.
SURVEY_X86_64_CLONES void WidenRow(int factor,
                                   const float* __restrict src,
                                   int ws,
                                   const int* __restrict x0,
                                   const float* __restrict fx,
                                   int w,
                                   float* __restrict dst) {
  if (factor == 2) {
    WidenRowByT<2>(src, ws, x0, fx, w, dst);
    return;
  }
  if (factor == 4) {
    WidenRowByT<4>(src, ws, x0, fx, w, dst);
    return;
  }
  for (int x = 0; x < w; ++x) {
    const int sx = x0[x];
    const int sx1 = std::min(sx + 1, ws - 1);
    dst[x] = src[sx] * (1.0f - fx[x]) + src[sx1] * fx[x];
  }
}

// The source of full-resolution index i on a pyramid level `factor` times
// coarser (m samples), as cv::resize(INTER_LINEAR) maps an exact factor:
// x_src = (i + 0.5) / factor - 0.5 clamped to the first and last sample;
// left sample *i0 and the weight *f of the next. It depends on i and the
// factor only, not on the image size (resize's m / n does, when the size is
// not a multiple of the factor): a pixel gets the same features in any window
// that starts on a multiple of the factor (raster::TileGrid's alignment).
void PyramidSource(int i, int m, int factor, int* i0, float* f) {
  float t = (static_cast<float>(i) + 0.5f) / static_cast<float>(factor) - 0.5f;
  int s = static_cast<int>(std::floor(t));
  t -= static_cast<float>(s);
  if (s < 0) {
    s = 0;
    t = 0.0f;
  }
  if (s >= m - 1) {
    s = m - 1;
    t = 0.0f;
  }
  *i0 = s;
  *f = t;
}

// out = wa * a + wb * b.
SURVEY_X86_64_CLONES void BlendRows(const float* __restrict a,
                                    const float* __restrict b,
                                    float wa,
                                    float wb,
                                    int w,
                                    float* __restrict out) {
  for (int x = 0; x < w; ++x) out[x] = a[x] * wa + b[x] * wb;
}

const SrgbTable& Srgb() {
  static const SrgbTable table;
  return table;
}

}  // namespace

void BgrToLab(const cv::Mat& bgr, cv::Mat* l, cv::Mat* a, cv::Mat* b, cv::Mat* l8) {
  const SrgbTable& table = Srgb();
  l8->create(bgr.size(), CV_8UC1);
  for (int r = 0; r < bgr.rows; ++r) {
    BgrRowToLab(bgr.ptr<uint8_t>(r),
                bgr.cols,
                table.linear,
                l->ptr<float>(r),
                a->ptr<float>(r),
                b->ptr<float>(r),
                l8->ptr<uint8_t>(r));
  }
}

namespace {

// Index i reflected into [0, n) as BORDER_REFLECT_101 (|i| < n).
inline int Reflect101(int i, int n) { return i < 0 ? -i : (i >= n ? 2 * n - 2 - i : i); }

// One row of cv::pyrDown's horizontal pass on 8 bits, kept in integers:
// out[x] = [1 4 6 4 1] . src[2x-2 .. 2x+2] (borders reflected, 101).
SURVEY_X86_64_CLONES void PyrDownRowU8(const uint8_t* __restrict src,
                                       int w,
                                       int wd,
                                       uint16_t* __restrict out) {
  auto tap = [&](int x) {
    return static_cast<uint16_t>(src[Reflect101(2 * x - 2, w)] + 4 * src[Reflect101(2 * x - 1, w)] +
                                 6 * src[Reflect101(2 * x, w)] + 4 * src[Reflect101(2 * x + 1, w)] +
                                 src[Reflect101(2 * x + 2, w)]);
  };
  out[0] = tap(0);
  int x = 1;
  for (; 2 * x + 2 < w; ++x) {
    const uint8_t* p = src + 2 * x - 2;
    out[x] = static_cast<uint16_t>(p[0] + 4 * p[1] + 6 * p[2] + 4 * p[3] + p[4]);
  }
  for (; x < wd; ++x) out[x] = tap(x);
}

// cv::pyrDown's vertical pass over five horizontal-pass rows, scaled to float.
SURVEY_X86_64_CLONES void PyrDownColumns(const uint16_t* const* r, int wd, float* __restrict out) {
  const uint16_t* __restrict a = r[0];
  const uint16_t* __restrict b = r[1];
  const uint16_t* __restrict c = r[2];
  const uint16_t* __restrict d = r[3];
  const uint16_t* __restrict e = r[4];
  for (int x = 0; x < wd; ++x) {
    const uint32_t sum = a[x] + 4u * b[x] + 6u * c[x] + 4u * d[x] + e[x];
    out[x] = static_cast<float>(sum) * (1.0f / 256.0f);
  }
}

// cv::pyrDown of an 8-bit image (at least 3 x 3) to a float one, exactly as
// cv::pyrDown of its float copy (the sums are integers below 2^24); `rows`
// is scratch.
void PyrDownU8(const cv::Mat& src, cv::Mat* dst, cv::Mat* rows) {
  const int w = src.cols, h = src.rows, wd = (w + 1) / 2, hd = (h + 1) / 2;
  rows->create(h, wd, CV_16U);
  for (int y = 0; y < h; ++y) PyrDownRowU8(src.ptr<uint8_t>(y), w, wd, rows->ptr<uint16_t>(y));
  dst->create(hd, wd, CV_32F);
  for (int y = 0; y < hd; ++y) {
    const uint16_t* r[5];
    for (int t = 0; t < 5; ++t) r[t] = rows->ptr<uint16_t>(Reflect101(2 * y - 2 + t, h));
    PyrDownColumns(r, wd, dst->ptr<float>(y));
  }
}

// Register blocks of the Gabor passes: B vectors VF (8 or 16 columns) per
// output, chosen so that J outputs keep about 8 independent sums in flight.
constexpr int kGaborMaxCols = 64;  // 16 columns x the largest B

template <typename VF>
constexpr int kLanes = sizeof(VF) / sizeof(float);

// Tap sums of one block of B vectors VF from column x, for J outputs: acc[j] =
// sum_t k[j][t] src_j[t][x..], t in order, where src_j is `a`, or `b` for the
// bits j set in kFromB (n row pointers each).
template <typename VF, int J, int B, unsigned kFromB>
inline __attribute__((always_inline)) void TapBlock(const float* const* a,
                                                    const float* const* b,
                                                    const float* const (&k)[J],
                                                    int n,
                                                    int x,
                                                    VF (&acc)[J][B]) {
  for (int j = 0; j < J; ++j) {
    for (int v = 0; v < B; ++v) acc[j][v] = VF{};
  }
  for (int t = 0; t < n; ++t) {
    VF va[B], vb[B] = {};
    for (int v = 0; v < B; ++v) {
      std::memcpy(&va[v], a[t] + x + kLanes<VF> * v, sizeof(VF));
      if constexpr (kFromB != 0) std::memcpy(&vb[v], b[t] + x + kLanes<VF> * v, sizeof(VF));
    }
    for (int j = 0; j < J; ++j) {
      const float kt = k[j][t];
      for (int v = 0; v < B; ++v) acc[j][v] += kt * (((kFromB >> j) & 1u) ? vb[v] : va[v]);
    }
  }
}

// Stores the first min(B lanes, w - x) columns of v (if any) at out + x.
template <typename VF, int B>
inline __attribute__((always_inline)) void StoreBlock(const VF (&v)[B], int x, int w, float* out) {
  if (x + kLanes<VF> * B <= w) {
    std::memcpy(out + x, v, sizeof(v));
  } else if (x < w) {
    std::memcpy(out + x, v, (w - x) * sizeof(float));
  }
}

// Row pass of J kernels over one padded row `in` (wp + n - 1 values): out[j]
// = in * k[j] on wp columns (a multiple of kGaborMaxCols).
template <typename VF, int J, int B>
inline __attribute__((always_inline)) void GaborRows(const float* in,
                                                     const float* const (&k)[J],
                                                     int n,
                                                     int wp,
                                                     const float** taps,
                                                     float* const (&out)[J]) {
  for (int t = 0; t < n; ++t) taps[t] = in + t;
  for (int x = 0; x < wp; x += kLanes<VF> * B) {
    VF acc[J][B];
    TapBlock<VF, J, B, 0>(taps, nullptr, k, n, x, acc);
    for (int j = 0; j < J; ++j) StoreBlock<VF, B>(acc[j], x, wp, out[j]);
  }
}

// The energy |re|^2 + |im|^2 of one block, with the DC correction:
// re = sum_re - k_re bl, im = sum_im - k_im bl.
template <typename VF, int B>
inline __attribute__((always_inline)) void BlockEnergy(const VF (&sum_re)[B],
                                                       const VF (&sum_im)[B],
                                                       float k_re,
                                                       float k_im,
                                                       const float* bl,
                                                       VF (&e)[B]) {
  for (int v = 0; v < B; ++v) {
    VF blur;
    std::memcpy(&blur, bl + kLanes<VF> * v, sizeof(blur));
    const VF re = sum_re[v] - k_re * blur, im = sum_im[v] - k_im * blur;
    e[v] = re * re + im * im;
  }
}

// The kernels and DC terms of one orientation (u, v) of the bank (header):
// cx + i sx = G(x) e^{iux} along rows, cy + i sy = G(y) e^{ivy} along columns,
// and the DC of the product, k_re + i k_im, which the zero-mean filter takes
// off times the blur.
struct GaborOrientation {
  std::vector<float> cx, sx, cy, sy;
  float k_re = 0.0f, k_im = 0.0f;      // orientation (u, v)
  float k_re_m = 0.0f, k_im_m = 0.0f;  // its mirror (-u, v)

  GaborOrientation(const std::vector<float>& gauss, double u, double v) {
    const int n = static_cast<int>(gauss.size()), radius = n / 2;
    cx.resize(n);
    sx.resize(n);
    cy.resize(n);
    sy.resize(n);
    double dc_cx = 0, dc_sx = 0, dc_cy = 0, dc_sy = 0;
    for (int i = 0; i < n; ++i) {
      const double x = i - radius;
      cx[i] = gauss[i] * static_cast<float>(std::cos(u * x));
      sx[i] = gauss[i] * static_cast<float>(std::sin(u * x));
      cy[i] = gauss[i] * static_cast<float>(std::cos(v * x));
      sy[i] = gauss[i] * static_cast<float>(std::sin(v * x));
      dc_cx += cx[i];
      dc_sx += sx[i];
      dc_cy += cy[i];
      dc_sy += sy[i];
    }
    k_re = static_cast<float>(dc_cx * dc_cy - dc_sx * dc_sy);
    k_im = static_cast<float>(dc_cx * dc_sy + dc_sx * dc_cy);
    // (-u, v): cx even, sx odd in u.
    k_re_m = static_cast<float>(dc_cx * dc_cy + dc_sx * dc_sy);
    k_im_m = static_cast<float>(dc_cx * dc_sy - dc_sx * dc_cy);
  }
};

// Pads a CV_32F image by r pixels on every side, reflecting (101), to
// (rows + 2 r) x (wp + 2 r) with zeros right of column cols + 2 r.
void PadReflect(const cv::Mat& src, int r, int wp, cv::Mat* dst) {
  const int w = src.cols, h = src.rows;
  dst->create(h + 2 * r, wp + 2 * r, CV_32F);
  for (int y = 0; y < h + 2 * r; ++y) {
    const float* in = src.ptr<float>(cv::borderInterpolate(y - r, h, cv::BORDER_REFLECT_101));
    float* out = dst->ptr<float>(y);
    for (int i = 0; i < r; ++i) {
      out[i] = in[cv::borderInterpolate(i - r, w, cv::BORDER_REFLECT_101)];
      out[r + w + i] = in[cv::borderInterpolate(w + i, w, cv::BORDER_REFLECT_101)];
    }
    std::memcpy(out + r, in, w * sizeof(float));
    std::fill(out + w + 2 * r, out + wp + 2 * r, 0.0f);
  }
}

// Separable complex Gabor filter bank at one decimation level (see header for
// the factorisation): energy |g_o * L|^2 per orientation o, every filter made
// zero-mean. Row pass: Rc = L * (G cos ux), Rs = L * (G sin ux); column pass:
// Re = Rc*Cy - Rs*Sy, Im = Rc*Sy + Rs*Cy. The orientations share work:
//   theta = 0 (v = 0): Sy = 0, Cy = G, so Re = Rc*G, Im = Rs*G;
//   theta = pi/2 (u = 0): Rc = the row pass of the blur, Rs = 0, so
//     Re = Rb*Cy, Im = Rb*Sy, read with the blur's own column pass;
//   theta and pi - theta ((u, v) and (-u, v)): the same Rc and -Rs, so with
//     A = Rc*Cy, B = Rs*Sy, C = Rc*Sy, D = Rs*Cy one column pass gives both,
//     Re = A -+ B, Im = C +- D.
// (The exact symmetries replace cos and sin of pi/2 and pi - theta, which
// are not exactly 0 and mirrored in floating point: energies change at the
// level of float rounding.)
using Mats = std::vector<cv::Mat>;

// (The work of GaborEnergies, VF wide.)
template <typename VF>
inline __attribute__((always_inline)) void GaborEnergiesT(const cv::Mat& level,
                                                          double wavelength_px,
                                                          int orientations,
                                                          GaborScratch* s,
                                                          std::vector<cv::Mat>* energies) {
  const double sigma = 0.5 * wavelength_px;
  const int radius = static_cast<int>(std::ceil(2.5 * sigma));
  const int n = 2 * radius + 1;
  const double k = 2.0 * kPi / wavelength_px;
  std::vector<float> gauss(n);
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = i - radius;
    gauss[i] = static_cast<float>(std::exp(-0.5 * x * x / (sigma * sigma)));
    sum += gauss[i];
  }
  for (float& g : gauss) g = static_cast<float>(g / sum);

  const int w = level.cols, h = level.rows, hp = h + 2 * radius;
  const int wp = (w + kGaborMaxCols - 1) / kGaborMaxCols * kGaborMaxCols;
  PadReflect(level, radius, wp, &s->padded);
  s->rb.create(hp, wp, CV_32F);
  s->rc.create(hp, wp, CV_32F);
  s->rs.create(hp, wp, CV_32F);
  s->blur.create(h, wp, CV_32F);
  energies->resize(orientations);
  for (cv::Mat& e : *energies) e.create(h, w, CV_32F);
  std::vector<const float*> ta(n), tb(n);
  // Column pass of output row y reads rows y .. y + n - 1 of m (and of m2).
  auto rows_of = [&](const cv::Mat& m, int y, std::vector<const float*>* t) {
    for (int i = 0; i < n; ++i) (*t)[i] = m.ptr<float>(y + i);
  };
  const GaborOrientation o0(gauss, k, 0.0), o90(gauss, 0.0, k);
  const float* g = gauss.data();

  // Row pass of the blur and of theta = 0.
  for (int y = 0; y < hp; ++y) {
    const float* const kr[3] = {g, o0.cx.data(), o0.sx.data()};
    float* const out[3] = {s->rb.ptr<float>(y), s->rc.ptr<float>(y), s->rs.ptr<float>(y)};
    GaborRows<VF, 3, 2>(s->padded.ptr<float>(y), kr, n, wp, ta.data(), out);
  }
  // Column passes: the blur (with theta = pi/2 for an even count), theta = 0.
  const bool has_90 = orientations % 2 == 0;
  for (int y = 0; y < h; ++y) {
    rows_of(s->rb, y, &ta);
    float* bl = s->blur.ptr<float>(y);
    for (int x = 0; x < wp; x += 2 * kLanes<VF>) {
      if (has_90) {
        const float* const kc[3] = {g, o90.cy.data(), o90.sy.data()};
        VF acc[3][2], e[2];
        TapBlock<VF, 3, 2, 0>(ta.data(), nullptr, kc, n, x, acc);
        StoreBlock<VF, 2>(acc[0], x, wp, bl);
        BlockEnergy<VF, 2>(acc[1], acc[2], o90.k_re, o90.k_im, bl + x, e);
        StoreBlock<VF, 2>(e, x, w, (*energies)[orientations / 2].ptr<float>(y));
      } else {
        const float* const kc[1] = {g};
        VF acc[1][2];
        TapBlock<VF, 1, 2, 0>(ta.data(), nullptr, kc, n, x, acc);
        StoreBlock<VF, 2>(acc[0], x, wp, bl);
      }
    }
    rows_of(s->rc, y, &ta);
    rows_of(s->rs, y, &tb);
    const float* const kc[2] = {g, g};
    for (int x = 0; x < wp; x += 4 * kLanes<VF>) {
      VF acc[2][4], e[4];
      TapBlock<VF, 2, 4, 2u>(ta.data(), tb.data(), kc, n, x, acc);
      BlockEnergy<VF, 4>(acc[0], acc[1], o0.k_re, o0.k_im, bl + x, e);
      StoreBlock<VF, 4>(e, x, w, (*energies)[0].ptr<float>(y));
    }
  }
  // The pairs theta, pi - theta.
  for (int o = 1; 2 * o < orientations; ++o) {
    const double theta = kPi * o / orientations;
    const GaborOrientation d(gauss, k * std::cos(theta), k * std::sin(theta));
    for (int y = 0; y < hp; ++y) {
      const float* const kr[2] = {d.cx.data(), d.sx.data()};
      float* const out[2] = {s->rc.ptr<float>(y), s->rs.ptr<float>(y)};
      GaborRows<VF, 2, 4>(s->padded.ptr<float>(y), kr, n, wp, ta.data(), out);
    }
    const float* const kc[4] = {d.cy.data(), d.sy.data(), d.sy.data(), d.cy.data()};
    for (int y = 0; y < h; ++y) {
      rows_of(s->rc, y, &ta);
      rows_of(s->rs, y, &tb);
      const float* bl = s->blur.ptr<float>(y);
      for (int x = 0; x < wp; x += 2 * kLanes<VF>) {
        VF acc[4][2], re[2], im[2], e[2];
        // A = Rc*Cy, B = Rs*Sy, C = Rc*Sy, D = Rs*Cy.
        TapBlock<VF, 4, 2, 0b1010u>(ta.data(), tb.data(), kc, n, x, acc);
        for (int v = 0; v < 2; ++v) {
          re[v] = acc[0][v] - acc[1][v];
          im[v] = acc[2][v] + acc[3][v];
        }
        BlockEnergy<VF, 2>(re, im, d.k_re, d.k_im, bl + x, e);
        StoreBlock<VF, 2>(e, x, w, (*energies)[o].ptr<float>(y));
        for (int v = 0; v < 2; ++v) {
          re[v] = acc[0][v] + acc[1][v];
          im[v] = acc[2][v] - acc[3][v];
        }
        BlockEnergy<VF, 2>(re, im, d.k_re_m, d.k_im_m, bl + x, e);
        StoreBlock<VF, 2>(e, x, w, (*energies)[orientations - o].ptr<float>(y));
      }
    }
  }
}

// Versions for AVX-512 (16 lanes), AVX2+FMA and baseline (8), chosen by
// ActiveIsa(); every lane computes alike.
#if SURVEY_X86_64
SURVEY_TARGET_AVX512 void GaborEnergiesAvx512(
    const cv::Mat& level, double lambda_px, int orientations, GaborScratch* s, Mats* e) {
  GaborEnergiesT<V16f>(level, lambda_px, orientations, s, e);
}
SURVEY_TARGET_AVX2 void GaborEnergiesAvx2(
    const cv::Mat& level, double lambda_px, int orientations, GaborScratch* s, Mats* e) {
  GaborEnergiesT<V8f>(level, lambda_px, orientations, s, e);
}
#endif
void GaborEnergiesBaseline(
    const cv::Mat& level, double lambda_px, int orientations, GaborScratch* s, Mats* e) {
  GaborEnergiesT<V8f>(level, lambda_px, orientations, s, e);
}

void GaborEnergies(
    const cv::Mat& level, double lambda_px, int orientations, GaborScratch* s, Mats* e) {
  SURVEY_ISA_PICK(GaborEnergies)(level, lambda_px, orientations, s, e);
}

}  // namespace

void FeatureOptions::Check() const {
  if (!(variance_window_m > 0.0 && variance_window_m <= 50.0)) {
    throw OptionError(StrCat("variance_window_m must be in (0, 50], got ", variance_window_m));
  }
  if (gabor_wavelengths_m.empty() || gabor_wavelengths_m.size() > 4) {
    throw OptionError("gabor_wavelengths_m must have 1 to 4 values");
  }
  for (double w : gabor_wavelengths_m) {
    if (!(w > 0.0 && w <= 200.0)) {
      throw OptionError(StrCat("gabor wavelength must be in (0, 200] m, got ", w));
    }
  }
  if (gabor_orientations < 2 || gabor_orientations > 8) {
    throw OptionError(StrCat("gabor_orientations must be in [2, 8], got ", gabor_orientations));
  }
}

std::vector<std::string> FeatureNames(const FeatureOptions& options,
                                      raster::BandLayout layout,
                                      int* intensity_count) {
  std::vector<std::string> names;
  if (layout == raster::BandLayout::kGray) {
    names = {"L", "log_var_L"};
  } else {
    names = {"L", "a", "b", "log_var_L"};
    if (layout == raster::BandLayout::kRgbNir) names.push_back("ndvi");
  }
  if (intensity_count) *intensity_count = static_cast<int>(names.size());
  for (double w : options.gabor_wavelengths_m) names.push_back(WavelengthName(w));
  names.push_back("gabor_aniso");
  return names;
}

FeatureExtractor::FeatureExtractor(const FeatureOptions& options) : options_(options) {
  options_.Check();
}

void FeatureExtractor::Compute(const raster::Image& image, double gsd_m, FeatureStack* out) {
  SURVEY_CHECK(out != nullptr);
  Prepare(image, gsd_m);
  ComputePlanes(out);
}

void FeatureExtractor::ComputePlanes(FeatureStack* out) {
  SURVEY_CHECK(out != nullptr);
  SURVEY_CHECK(!names_.empty()) << "ComputePlanes() before Prepare()";
  out->names = names_;
  out->intensity_count = intensity_count_;
  const int d = static_cast<int>(names_.size());
  out->planes.resize(d);
  for (auto& p : out->planes) p.create(size_, CV_32F);
  float* dst[kMaxFeatures];
  for (int r = 0; r < size_.height; ++r) {
    for (int k = 0; k < d; ++k) dst[k] = out->planes[k].ptr<float>(r);
    ComputeRow(r, dst);
  }
}

void FeatureExtractor::Widen(LowResPlane* p) {
  const int ws = p->low.cols, w = size_.width;
  wide_x0_.resize(w);
  wide_fx_.resize(w);
  for (int x = 0; x < w; ++x) PyramidSource(x, ws, p->factor, &wide_x0_[x], &wide_fx_[x]);
  // Pyramid levels 2 or 4 times narrower: the sources repeat with that
  // period away from the ends, so the gather-free row kernel.
  const int factor = p->factor;
  bool periodic = false;
  if ((factor == 2 || factor == 4) && ws >= 3 && factor * (ws - 1) <= w) {
    // (The right source stays inside the row without clamping.)
    periodic = wide_x0_[factor * (ws - 1) - 1] <= ws - 2;
    for (int x = 2 * factor; x < factor * (ws - 1); ++x) {
      periodic = periodic && wide_x0_[x] == wide_x0_[x - factor] + 1 &&
                 wide_fx_[x] == wide_fx_[x - factor];
    }
  }
  p->wide.create(p->low.rows, w, CV_32F);
  for (int y = 0; y < p->low.rows; ++y) {
    WidenRow(periodic ? factor : 0,
             p->low.ptr<float>(y),
             ws,
             wide_x0_.data(),
             wide_fx_.data(),
             w,
             p->wide.ptr<float>(y));
  }
}

void FeatureExtractor::Prepare(const raster::Image& image, double gsd_m) {
  if (!(gsd_m > 0.0)) throw OptionError(StrCat("GSD must be positive, got ", gsd_m));
  SURVEY_CHECK(!image.colour.empty());
  const cv::Size size = image.colour.size();
  for (double w : options_.gabor_wavelengths_m) {
    if (w / gsd_m < 2.5) {
      throw IncompatibleError(StrCat("Gabor wavelength ",
                                     w,
                                     " m is under 2.5 pixels at a GSD of ",
                                     gsd_m,
                                     " m: the model suits imagery of at most ",
                                     w / 2.5,
                                     " m per pixel (train one with longer wavelengths)"));
    }
  }
  if (image.layout == raster::BandLayout::kRgbNir) {
    SURVEY_CHECK(!image.nir.empty());
  }
  size_ = size;
  layout_ = image.layout;
  colour_ = image.colour;
  nir_ = image.nir;
  names_ = FeatureNames(options_, image.layout, &intensity_count_);
  SURVEY_CHECK(names_.size() <= static_cast<size_t>(kMaxFeatures));

  // 8-bit L, for the local variance and the Gabor pyramid.
  if (image.layout == raster::BandLayout::kGray) {
    l8_ = image.colour;
  } else {
    const SrgbTable& table = Srgb();
    l8_.create(size, CV_8UC1);
    row_l_.resize(size.width);
    for (int r = 0; r < size.height; ++r) {
      BgrRowToL8(image.colour.ptr<uint8_t>(r),
                 size.width,
                 table.linear,
                 row_l_.data(),
                 l8_.ptr<uint8_t>(r));
    }
  }

  // Local variance window (applied row by row in ComputeRow()).
  int win = static_cast<int>(std::lround(options_.variance_window_m / gsd_m));
  win = std::max(3, win | 1);
  const int smallest = std::min(size.width, size.height);
  if (win > smallest) win = std::max(1, (smallest - 1) | 1);
  if (win > kMaxWindow) {
    throw IncompatibleError(StrCat("variance window of ",
                                   options_.variance_window_m,
                                   " m is ",
                                   win,
                                   " pixels at a GSD of ",
                                   gsd_m,
                                   " m; at most ",
                                   kMaxWindow,
                                   " are supported"));
  }
  variance_window_ = win;
  sums_row_ = -2;

  // Gabor energies on a pyramid of L: each wavelength at the level that brings
  // it to 3-6 pixels.
  // Levels are rebuilt per call (the image changes) into kept buffers.
  // Level 0 (float L) only when a wavelength is filtered there; level 1 comes
  // straight from the 8-bit L.
  if (gabor_level_.empty()) gabor_level_.resize(1);
  bool level0_built = false;
  auto level_size = [&](size_t level) { return level == 0 ? size : gabor_level_[level].size(); };
  size_t levels_built = 1;
  const size_t nw = options_.gabor_wavelengths_m.size();
  frequency_.resize(nw + 1);
  for (size_t wi = 0; wi < nw; ++wi) {
    const double wavelength_px = options_.gabor_wavelengths_m[wi] / gsd_m;
    size_t level = 0;
    double lambda = wavelength_px;
    while (lambda >= 6.0 && level_size(level).width >= 32 && level_size(level).height >= 32) {
      if (level + 1 >= levels_built) {
        if (level + 1 >= gabor_level_.size()) gabor_level_.emplace_back();
        if (level == 0) {
          PyrDownU8(l8_, &gabor_level_[1], &pyramid_rows_);
        } else {
          cv::pyrDown(gabor_level_[level], gabor_level_[level + 1]);
        }
        levels_built = level + 2;
      }
      ++level;
      lambda *= 0.5;
    }
    if (level == 0 && !level0_built) {
      l8_.convertTo(gabor_level_[0], CV_32F);
      level0_built = true;
    }
    std::vector<cv::Mat>& energies = energies_;
    GaborEnergies(gabor_level_[level], lambda, options_.gabor_orientations, &scratch_, &energies);
    const int smooth = std::max(3, static_cast<int>(std::lround(lambda)) | 1);
    for (auto& e : energies) {
      BoxFilterReflect(e, smooth, &scratch_.box);
      std::swap(e, scratch_.box);
    }
    frequency_[wi].factor = 1 << level;
    cv::Mat& mean_energy = frequency_[wi].low;
    energies[0].copyTo(mean_energy);
    for (size_t o = 1; o < energies.size(); ++o) mean_energy += energies[o];
    mean_energy *= 1.0 / static_cast<double>(energies.size());
    Log1p(mean_energy);
    Widen(&frequency_[wi]);
    if (wi == 0) {
      cv::Mat& emax = scratch_.emax;
      cv::Mat& emin = scratch_.emin;
      energies[0].copyTo(emax);
      energies[0].copyTo(emin);
      for (size_t o = 1; o < energies.size(); ++o) {
        cv::max(emax, energies[o], emax);
        cv::min(emin, energies[o], emin);
      }
      emax += 1.0f;
      emin += 1.0f;
      cv::divide(emax, emin, frequency_[nw].low);
      frequency_[nw].factor = 1 << level;
      cv::log(frequency_[nw].low, frequency_[nw].low);
      Widen(&frequency_[nw]);
    }
  }
}

void FeatureExtractor::ComputeRow(int r, float* const* dst) {
  SURVEY_CHECK(r >= 0 && r < size_.height);
  const int w = size_.width, h = size_.height;
  int next = 0;
  // Colour.
  if (layout_ == raster::BandLayout::kGray) {
    const uint8_t* g = colour_.ptr<uint8_t>(r);
    float* l = dst[next++];
    for (int x = 0; x < w; ++x) l[x] = g[x];
  } else {
    BgrRowToLab(colour_.ptr<uint8_t>(r), w, Srgb().linear, dst[0], dst[1], dst[2], nullptr);
    next = 3;
  }

  // Local variance of L over the window: E[L^2] - E[L]^2 from exact integer
  // window sums of the 8-bit plane (reflected borders), then log(1 + var).
  // Column sums slide down when rows come in order.
  {
    const int win = variance_window_, half = win / 2;
    auto row_at = [&](int rr) {
      if (rr < 0) rr = -rr - 1;  // BORDER_REFLECT
      if (rr >= h) rr = 2 * h - rr - 1;
      return l8_.ptr<uint8_t>(rr);
    };
    col_sum_.resize(w + 2 * half);
    col_sum2_.resize(w + 2 * half);
    uint32_t* s = col_sum_.data() + half;
    uint32_t* s2 = col_sum2_.data() + half;
    if (r == sums_row_ + 1) {
      SlideColumnSums(row_at(r + half), row_at(r - half - 1), w, s, s2);
    } else {
      const uint8_t* rows[kMaxWindow];
      for (int t = -half; t <= half; ++t) rows[t + half] = row_at(r + t);
      ColumnSums(rows, win, w, s, s2);
    }
    sums_row_ = r;
    for (int k = 0; k < half; ++k) {
      s[-1 - k] = s[k];
      s2[-1 - k] = s2[k];
      s[w + k] = s[w - 1 - k];
      s2[w + k] = s2[w - 1 - k];
    }
    win_sum_.resize(w);
    win_sum2_.resize(w);
    float* var = dst[next++];
    LocalVarianceRow(
        col_sum_.data(), col_sum2_.data(), win, w, win_sum_.data(), win_sum2_.data(), var);
    LogRow(var, w);
  }

  if (layout_ == raster::BandLayout::kRgbNir) {
    const uint8_t* n = nir_.ptr<uint8_t>(r);
    const uint8_t* c = colour_.ptr<uint8_t>(r);
    float* out = dst[next++];
    for (int x = 0; x < w; ++x) {
      const float nv = n[x], rv = c[3 * x + 2];
      out[x] = (nv - rv) / (nv + rv + 1.0f);
    }
  }

  // Frequency features: blend of two widened low-resolution rows.
  for (LowResPlane& p : frequency_) {
    const int hs = p.low.rows;
    int sy;
    float fy;
    PyramidSource(r, hs, p.factor, &sy, &fy);
    BlendRows(p.wide.ptr<float>(sy),
              p.wide.ptr<float>(std::min(sy + 1, hs - 1)),
              1.0f - fy,
              fy,
              w,
              dst[next++]);
  }
}

}  // namespace survey::classify

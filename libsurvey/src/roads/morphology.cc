#include "survey/roads/morphology.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "survey/util/error.h"

#include "bits.h"

namespace survey::roads {
namespace {

using Word = uint64_t;
constexpr int kBits = 64;

// A mask's rows packed: bit x % 64 of word x / 64 of row y is pixel (x, y).
struct Bits {
  int rows = 0, cols = 0, words = 0;
  std::vector<Word> data;
  void Resize(int r, int c) {
    rows = r;
    cols = c;
    words = (c + kBits - 1) / kBits;
    data.resize(static_cast<size_t>(rows) * words);
  }
  Word* Row(int y) { return data.data() + static_cast<size_t>(y) * words; }
  const Word* Row(int y) const { return data.data() + static_cast<size_t>(y) * words; }
};

// The bits past the last column take `fill`, so shifts bring in what lies
// outside the image.
void SetPadding(bool fill, Bits* b) {
  const int used = b->cols % kBits;
  if (used == 0) return;
  const Word pad = ~Word{0} << used;
  for (int y = 0; y < b->rows; ++y) {
    Word& w = b->Row(y)[b->words - 1];
    w = fill ? (w | pad) : (w & ~pad);
  }
}

void Pack(const cv::Mat& mask, Bits* b) {
  b->Resize(mask.rows, mask.cols);
  for (int y = 0; y < mask.rows; ++y) {
    const uint8_t* m = mask.ptr<uint8_t>(y);
    Word* out = b->Row(y);
    std::memset(out, 0, b->words * sizeof(Word));
    int x = 0;
    for (; x + 16 <= mask.cols; x += 16) out[x / kBits] |= Word{PackBytes16(m + x)} << (x % kBits);
    for (; x < mask.cols; ++x) {
      if (m[x]) out[x / kBits] |= Word{1} << (x % kBits);
    }
  }
}

void Unpack(const Bits& b, cv::Mat* out) {
  out->create(b.rows, b.cols, CV_8UC1);
  for (int y = 0; y < b.rows; ++y) {
    const Word* in = b.Row(y);
    uint8_t* o = out->ptr<uint8_t>(y);
    int x = 0;
    for (; x + 16 <= b.cols; x += 16) UnpackBits16((in[x / kBits] >> (x % kBits)) & 0xffff, o + x);
    for (; x < b.cols; ++x) o[x] = (in[x / kBits] >> (x % kBits) & 1) ? 255 : 0;
  }
}

// Half-widths of the element's rows (-1: an empty row), or false if some row
// is not an interval centred on the anchor column.
bool RowHalfWidths(const cv::Mat& kernel, std::vector<int>* half) {
  if (kernel.type() != CV_8UC1 || kernel.cols % 2 == 0 || kernel.rows % 2 == 0) return false;
  const int c = kernel.cols / 2;
  half->assign(kernel.rows, -1);
  bool any = false;
  for (int k = 0; k < kernel.rows; ++k) {
    const uint8_t* row = kernel.ptr<uint8_t>(k);
    int first = -1, last = -1, count = 0;
    for (int x = 0; x < kernel.cols; ++x) {
      if (!row[x]) continue;
      if (first < 0) first = x;
      last = x;
      ++count;
    }
    if (count == 0) continue;
    if (count != last - first + 1 || c - first != last - c) return false;
    (*half)[k] = c - first;
    any = true;
  }
  return any;
}

// One dilation (kErode false: OR) or erosion (AND) of `in` into `out`,
// source row by source row: its spreads over [-h, h] for each half-width h
// go to the output rows whose element rows of that half-width reach it.
// Rows outside the image are all kErode, which leaves the OR or AND as it
// is, so they are skipped.
template <bool kErode>
void Apply(const std::vector<int>& half, Bits* in, Bits* out, std::vector<Word>* buffer) {
  constexpr Word kFill = kErode ? ~Word{0} : 0;
  auto combine = [](Word a, Word b) { return kErode ? a & b : a | b; };
  SetPadding(kErode, in);
  out->Resize(in->rows, in->cols);
  std::fill(out->data.begin(), out->data.end(), kFill);
  const int n = in->words;
  int max_half = 0;
  for (int h : half) max_half = std::max(max_half, h);
  // The row with `guard` words of kFill either side (what lies outside the
  // image), then its spreads: spread + h * n is the row over [-h, h].
  const int guard = max_half / kBits + 1;
  buffer->assign(static_cast<size_t>(n + 2 * guard) + static_cast<size_t>(max_half + 1) * n, kFill);
  Word* row = buffer->data() + guard;
  Word* spread = buffer->data() + n + 2 * guard;
  const int cy = static_cast<int>(half.size()) / 2;
  for (int src = 0; src < in->rows; ++src) {
    std::copy(in->Row(src), in->Row(src) + n, row);
    std::copy(row, row + n, spread);
    for (int h = 1; h <= max_half; ++h) {
      const Word* prev = spread + static_cast<size_t>(h - 1) * n;
      Word* s = spread + static_cast<size_t>(h) * n;
      // Bit x of the row at x + h and at x - h.
      const int q = h / kBits, r = h % kBits;
      for (int i = 0; i < n; ++i) {
        Word right = row[i + q], left = row[i - q];
        if (r != 0) {
          right = (right >> r) | (row[i + q + 1] << (kBits - r));
          left = (left << r) | (row[i - q - 1] >> (kBits - r));
        }
        s[i] = combine(combine(prev[i], right), left);
      }
    }
    for (int k = 0; k < static_cast<int>(half.size()); ++k) {
      const int y = src - k + cy;
      if (half[k] < 0 || y < 0 || y >= in->rows) continue;
      const Word* s = spread + static_cast<size_t>(half[k]) * n;
      Word* o = out->Row(y);
      for (int i = 0; i < n; ++i) o[i] = combine(o[i], s[i]);
    }
  }
}

}  // namespace

void MorphologyBinary(const cv::Mat& mask, cv::MorphTypes op, const cv::Mat& kernel, cv::Mat* out) {
  SURVEY_CHECK(out != nullptr && mask.type() == CV_8UC1);
  SURVEY_CHECK(op == cv::MORPH_DILATE || op == cv::MORPH_ERODE || op == cv::MORPH_CLOSE ||
               op == cv::MORPH_OPEN)
      << "morphology op " << op;
  std::vector<int> half;
  // Elements under 7 pixels across: OpenCV's byte-wise SIMD beats packing
  // and unpacking the bits (0.25 against 0.32 ms for a 5 x 5 closing of
  // 1024 x 768).
  if (mask.empty() || !RowHalfWidths(kernel, &half) ||
      *std::max_element(half.begin(), half.end()) < 3) {
    cv::morphologyEx(mask, *out, op, kernel);
    return;
  }
  // Buffers kept per thread: fresh ones cost more in page faults than the
  // morphology itself.
  thread_local Bits a, b;
  thread_local std::vector<Word> row_buffer;
  Pack(mask, &a);
  auto apply = [&](bool erode) {
    if (erode) {
      Apply<true>(half, &a, &b, &row_buffer);
    } else {
      Apply<false>(half, &a, &b, &row_buffer);
    }
    std::swap(a, b);
  };
  if (op == cv::MORPH_DILATE || op == cv::MORPH_CLOSE) apply(false);
  if (op != cv::MORPH_DILATE) apply(true);
  if (op == cv::MORPH_OPEN) apply(false);
  Unpack(a, out);
}

}  // namespace survey::roads

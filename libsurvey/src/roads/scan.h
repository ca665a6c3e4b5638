// Byte scans of mask rows, eight bytes at a time through uniform stretches
// (for the run labelling and the skeleton graph; internal to roads/).
#pragma once

#include <cstdint>
#include <cstring>

namespace survey::roads {

constexpr uint64_t kLowBits = 0x0101010101010101ull;
constexpr uint64_t kHighBits = 0x8080808080808080ull;

// First column in [x, w) of `row` holding a non-zero byte, or w.
inline int FirstNonZero(const uint8_t* row, int x, int w) {
  for (; x + 8 <= w; x += 8) {
    uint64_t v;
    std::memcpy(&v, row + x, sizeof(v));
    if (v) return x + (__builtin_ctzll(v) >> 3);
  }
  for (; x < w; ++x) {
    if (row[x]) return x;
  }
  return w;
}

// First column in [x, w) of `row` holding a zero byte, or w. The lowest
// flag of (v - 1...1) & ~v & 8...8 marks exactly the first zero byte
// (higher ones may be borrows).
inline int FirstZero(const uint8_t* row, int x, int w) {
  for (; x + 8 <= w; x += 8) {
    uint64_t v;
    std::memcpy(&v, row + x, sizeof(v));
    const uint64_t zero = (v - kLowBits) & ~v & kHighBits;
    if (zero) return x + (__builtin_ctzll(zero) >> 3);
  }
  for (; x < w; ++x) {
    if (!row[x]) return x;
  }
  return w;
}

}  // namespace survey::roads

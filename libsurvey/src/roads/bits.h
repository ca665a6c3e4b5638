// Byte masks to bits and back, sixteen pixels at a time (for the bit-packed
// thinning and morphology; internal to roads/). SSE2 where the compiler
// targets it (every x86-64), else portable word arithmetic.
#pragma once

#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace survey::roads {

// Bytes 0..15 at `bytes` (non-zero = set) as bits 0..15.
inline uint32_t PackBytes16(const uint8_t* bytes) {
#if defined(__SSE2__)
  const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(bytes));
  const int zero = _mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_setzero_si128()));
  return ~static_cast<uint32_t>(zero) & 0xffffu;
#else
  uint32_t out = 0;
  for (int half = 0; half < 2; ++half) {
    uint64_t v;
    std::memcpy(&v, bytes + 8 * half, sizeof(v));
    // Fold each byte's bits into its bit 0, then gather bit 0 of the bytes.
    v |= (v >> 4) & 0x0f0f0f0f0f0f0f0full;
    v |= (v >> 2) & 0x0303030303030303ull;
    v |= (v >> 1) & 0x0101010101010101ull;
    v &= 0x0101010101010101ull;
    out |= static_cast<uint32_t>((v * 0x0102040810204080ull) >> 56) << (8 * half);
  }
  return out;
#endif
}

// Bits 0..15 of `b` as 16 bytes 0 / 255 at `bytes`.
inline void UnpackBits16(uint32_t b, uint8_t* bytes) {
#if defined(__SSE2__)
  // Bytes 0..7 take bits 0..7 (the low byte, spread), bytes 8..15 bits
  // 8..15; each then keeps its own bit.
  __m128i v = _mm_cvtsi32_si128(static_cast<int>(b));
  v = _mm_unpacklo_epi8(v, v);
  v = _mm_unpacklo_epi16(v, v);
  v = _mm_unpacklo_epi32(v, v);
  const __m128i bit = _mm_set_epi8(-128, 64, 32, 16, 8, 4, 2, 1, -128, 64, 32, 16, 8, 4, 2, 1);
  v = _mm_cmpeq_epi8(_mm_and_si128(v, bit), bit);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(bytes), v);
#else
  for (int half = 0; half < 2; ++half) {
    uint64_t v = (b >> (8 * half)) & 0xff;
    v = (v | v << 28) & 0x0000000f0000000full;
    v = (v | v << 14) & 0x0003000300030003ull;
    v = (v | v << 7) & 0x0101010101010101ull;
    v *= 0xff;
    std::memcpy(bytes + 8 * half, &v, sizeof(v));
  }
#endif
}

}  // namespace survey::roads

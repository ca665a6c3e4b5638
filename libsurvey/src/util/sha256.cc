// SHA-256: the library links neither OpenSSL nor a GDAL build that exports
// its internal hash. Portable C++, plus the x86 SHA extensions when the CPU
// has them (checked at run time): hashing the inputs of an ingest is serial
// work before the first tile is written, and the portable code took 77 ms
// of a 4 Mpx ingest (160 MB/s); the SHA-NI path runs at ~1.5 GB/s.
#include "survey/util/sha256.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <cpuid.h>
#include <immintrin.h>
#define SURVEY_SHA_NI 1
#endif

#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

#include "survey/util/error.h"

namespace survey {
namespace {

constexpr std::array<uint32_t, 64> kK = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};

uint32_t Rotr(uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

#ifdef SURVEY_SHA_NI
bool HaveShaNi() {
  // CPUID rather than __builtin_cpu_supports("sha"), which clang 14 lacks:
  // leaf 1 ECX bit 19 is SSE4.1, leaf 7 EBX bit 29 SHA.
  static const bool have = [] {
    unsigned a = 0, b = 0, c = 0, d = 0;
    if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & (1u << 19))) return false;
    return __get_cpuid_count(7, 0, &a, &b, &c, &d) && (b & (1u << 29)) != 0;
  }();
  return have;
}

// `blocks` 64-byte blocks into state (h0..h7), with the SHA-NI instructions
// (the layout dance of Intel's reference: the rounds work on ABEF / CDGH).
__attribute__((target("sha,sse4.1"))) void CompressShaNi(uint32_t state[8],
                                                         const uint8_t* data,
                                                         size_t blocks) {
  const __m128i kShuffle = _mm_set_epi64x(0x0c0d0e0f08090a0bULL, 0x0405060700010203ULL);
  __m128i tmp = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&state[0]));
  __m128i state1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&state[4]));
  tmp = _mm_shuffle_epi32(tmp, 0xB1);                // CDAB
  state1 = _mm_shuffle_epi32(state1, 0x1B);          // EFGH
  __m128i state0 = _mm_alignr_epi8(tmp, state1, 8);  // ABEF
  state1 = _mm_blend_epi16(state1, tmp, 0xF0);       // CDGH
  for (; blocks > 0; --blocks, data += 64) {
    const __m128i abef = state0, cdgh = state1;
    __m128i w[4];
    for (int i = 0; i < 16; ++i) {
      __m128i m;
      if (i < 4) {
        m = _mm_shuffle_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(data + 16 * i)),
                             kShuffle);
      } else {
        // W[t] = s1(W[t-2]) + W[t-7] + s0(W[t-15]) + W[t-16], four at a time.
        m = _mm_sha256msg1_epu32(w[i & 3], w[(i + 1) & 3]);
        m = _mm_add_epi32(m, _mm_alignr_epi8(w[(i + 3) & 3], w[(i + 2) & 3], 4));
        m = _mm_sha256msg2_epu32(m, w[(i + 3) & 3]);
      }
      w[i & 3] = m;
      __m128i k = _mm_add_epi32(m, _mm_loadu_si128(reinterpret_cast<const __m128i*>(&kK[4 * i])));
      state1 = _mm_sha256rnds2_epu32(state1, state0, k);
      k = _mm_shuffle_epi32(k, 0x0E);
      state0 = _mm_sha256rnds2_epu32(state0, state1, k);
    }
    state0 = _mm_add_epi32(state0, abef);
    state1 = _mm_add_epi32(state1, cdgh);
  }
  tmp = _mm_shuffle_epi32(state0, 0x1B);        // FEBA
  state1 = _mm_shuffle_epi32(state1, 0xB1);     // DCHG
  state0 = _mm_blend_epi16(tmp, state1, 0xF0);  // DCBA
  state1 = _mm_alignr_epi8(state1, tmp, 8);     // ABEF
  _mm_storeu_si128(reinterpret_cast<__m128i*>(&state[0]), state0);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(&state[4]), state1);
}
#endif

class Sha256 {
 public:
  explicit Sha256(bool portable = false) {
#ifdef SURVEY_SHA_NI
    sha_ni_ = !portable && HaveShaNi();
#else
    (void)portable;
#endif
  }

  void Update(const uint8_t* data, size_t size) {
    total_bytes_ += size;
#ifdef SURVEY_SHA_NI
    if (fill_ == 0 && size >= 64 && sha_ni_) {
      const size_t blocks = size / 64;
      CompressShaNi(h_, data, blocks);
      data += 64 * blocks;
      size -= 64 * blocks;
    }
#endif
    while (size > 0) {
      const size_t take = std::min(size, 64 - fill_);
      std::memcpy(block_ + fill_, data, take);
      fill_ += take;
      data += take;
      size -= take;
      if (fill_ == 64) {
#ifdef SURVEY_SHA_NI
        if (sha_ni_) {
          CompressShaNi(h_, block_, 1);
          fill_ = 0;
          continue;
        }
#endif
        Compress();
        fill_ = 0;
      }
    }
  }

  std::string HexDigest() {
    const uint64_t bits = total_bytes_ * 8;
    const uint8_t pad = 0x80;
    Update(&pad, 1);
    const uint8_t zero = 0;
    while (fill_ != 56) Update(&zero, 1);
    uint8_t length[8];
    for (int i = 0; i < 8; ++i) length[i] = static_cast<uint8_t>(bits >> (56 - 8 * i));
    Update(length, 8);
    std::string hex;
    char buf[9];
    for (uint32_t word : h_) {
      std::snprintf(buf, sizeof buf, "%08x", word);
      hex += buf;
    }
    return hex;
  }

 private:
  void Compress() {
    uint32_t w[64];
    for (int i = 0; i < 16; ++i) {
      w[i] = uint32_t{block_[4 * i]} << 24 | uint32_t{block_[4 * i + 1]} << 16 |
             uint32_t{block_[4 * i + 2]} << 8 | uint32_t{block_[4 * i + 3]};
    }
    for (int i = 16; i < 64; ++i) {
      const uint32_t s0 = Rotr(w[i - 15], 7) ^ Rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
      const uint32_t s1 = Rotr(w[i - 2], 17) ^ Rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
      w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3], e = h_[4], f = h_[5], g = h_[6], h = h_[7];
    for (int i = 0; i < 64; ++i) {
      const uint32_t t1 =
          h + (Rotr(e, 6) ^ Rotr(e, 11) ^ Rotr(e, 25)) + ((e & f) ^ (~e & g)) + kK[i] + w[i];
      const uint32_t t2 = (Rotr(a, 2) ^ Rotr(a, 13) ^ Rotr(a, 22)) + ((a & b) ^ (a & c) ^ (b & c));
      h = g;
      g = f;
      f = e;
      e = d + t1;
      d = c;
      c = b;
      b = a;
      a = t1 + t2;
    }
    const uint32_t add[8] = {a, b, c, d, e, f, g, h};
    for (int i = 0; i < 8; ++i) h_[i] += add[i];
  }

  uint32_t h_[8] = {0x6a09e667,
                    0xbb67ae85,
                    0x3c6ef372,
                    0xa54ff53a,
                    0x510e527f,
                    0x9b05688c,
                    0x1f83d9ab,
                    0x5be0cd19};
  uint8_t block_[64] = {};
  size_t fill_ = 0;
  uint64_t total_bytes_ = 0;
  bool sha_ni_ = false;
};

}  // namespace

namespace internal {
std::string PortableSha256Hex(const void* data, size_t size) {
  Sha256 sha(/*portable=*/true);
  sha.Update(static_cast<const uint8_t*>(data), size);
  return sha.HexDigest();
}
}  // namespace internal

std::string Sha256Hex(const void* data, size_t size) {
  Sha256 sha;
  sha.Update(static_cast<const uint8_t*>(data), size);
  return sha.HexDigest();
}

std::string Sha256OfFile(const std::string& path, int64_t* size_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(StrCat(path, ": cannot read (for its checksum)"));
  Sha256 sha;
  std::vector<char> buf(1 << 20);
  int64_t total = 0;
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const std::streamsize got = in.gcount();
    if (got <= 0) break;
    sha.Update(reinterpret_cast<const uint8_t*>(buf.data()), static_cast<size_t>(got));
    total += got;
  }
  if (in.bad()) throw InputError(StrCat(path, ": read error (for its checksum)"));
  if (size_bytes) *size_bytes = total;
  return sha.HexDigest();
}

}  // namespace survey

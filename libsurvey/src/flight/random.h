// Internal to flight: a portable seeded normal generator (SplitMix64 and
// Box-Muller), the same numbers on every platform and standard library.
#pragma once

#include <cmath>
#include <cstdint>

namespace survey::flight::internal {

struct NormalState {
  uint64_t state = 0;
  bool has_spare = false;
  double spare = 0.0;
};

inline double NextUniform(NormalState* s) {
  uint64_t z = (s->state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return (static_cast<double>(z >> 11) + 0.5) * (1.0 / 9007199254740992.0);  // (0, 1)
}

inline double NextNormal(NormalState* s) {
  if (s->has_spare) {
    s->has_spare = false;
    return s->spare;
  }
  constexpr double kTwoPi = 6.283185307179586476925;
  const double u1 = NextUniform(s);
  const double u2 = NextUniform(s);
  const double r = std::sqrt(-2.0 * std::log(u1));
  s->spare = r * std::sin(kTwoPi * u2);
  s->has_spare = true;
  return r * std::cos(kTwoPi * u2);
}

}  // namespace survey::flight::internal

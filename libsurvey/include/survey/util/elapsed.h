// Wall-clock time of a program's stages, for logs and the per-module times
// the verbs report (never for decisions).
#pragma once

#include <chrono>

namespace survey {

// Milliseconds from `start` to now.
inline double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// Milliseconds from `*lap` to now, and `*lap` set to now: the time of the
// stage that just ended, with the clock ready for the next.
inline double MsSince(std::chrono::steady_clock::time_point* lap) {
  const auto now = std::chrono::steady_clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - *lap).count();
  *lap = now;
  return ms;
}

}  // namespace survey

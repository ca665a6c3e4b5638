#include "survey/util/isa.h"

#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>

#include "survey/util/error.h"

namespace survey {

namespace internal {
std::atomic<int> active_isa{-1};
}  // namespace internal

const char* IsaName(Isa isa) {
  switch (isa) {
    case Isa::kAvx512:
      return "avx512";
    case Isa::kAvx2:
      return "avx2";
    case Isa::kBaseline:
      break;
  }
  return "baseline";
}

Isa CpuIsa() {
#if SURVEY_X86_64
  __builtin_cpu_init();
#if defined(__clang__)
  // Clang 14 knows no level names here (the fuzz build, tests/fuzz): the
  // features that make them, as far as it names them.
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512vl")) {
    return Isa::kAvx512;
  }
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
      __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2")) {
    return Isa::kAvx2;
  }
#else
  if (__builtin_cpu_supports("x86-64-v4")) return Isa::kAvx512;
  if (__builtin_cpu_supports("x86-64-v3")) return Isa::kAvx2;
#endif
#endif
  return Isa::kBaseline;
}

namespace internal {

Isa InitActiveIsa() {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  const int v = active_isa.load(std::memory_order_relaxed);
  if (v >= 0) return static_cast<Isa>(v);
  Isa isa = CpuIsa();
  if (const char* env = std::getenv("SURVEY_ISA"); env != nullptr && *env != '\0') {
    Isa cap;
    if (std::strcmp(env, "baseline") == 0) {
      cap = Isa::kBaseline;
    } else if (std::strcmp(env, "avx2") == 0) {
      cap = Isa::kAvx2;
    } else if (std::strcmp(env, "avx512") == 0) {
      cap = Isa::kAvx512;
    } else {
      throw OptionError(std::string("SURVEY_ISA must be baseline, avx2 or avx512, got '") + env +
                        "'");
    }
    if (static_cast<int>(cap) < static_cast<int>(isa)) isa = cap;
  }
  active_isa.store(static_cast<int>(isa), std::memory_order_relaxed);
  return isa;
}

}  // namespace internal

ScopedIsa::ScopedIsa(Isa isa) : previous_(ActiveIsa()) {
  if (static_cast<int>(isa) > static_cast<int>(CpuIsa())) {
    throw OptionError(std::string("this CPU cannot run the ") + IsaName(isa) +
                      " kernels (it supports up to " + IsaName(CpuIsa()) + ")");
  }
  internal::active_isa.store(static_cast<int>(isa), std::memory_order_relaxed);
}

ScopedIsa::~ScopedIsa() {
  internal::active_isa.store(static_cast<int>(previous_), std::memory_order_relaxed);
}

}  // namespace survey

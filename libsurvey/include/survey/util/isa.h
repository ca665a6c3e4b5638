// Instruction-set versions of the hand-vectorised kernels (classify/: the
// Gaussian-mixture argmin, the box filter, the Gabor bank), and which one
// runs.
//
// On x86-64 each kernel is compiled three times: for x86-64-v4 (AVX-512,
// 16 float lanes), x86-64-v3 (AVX2 + FMA) and the baseline the build
// targets; elsewhere only the baseline exists. ActiveIsa() picks the best the
// CPU supports, capped by the environment variable SURVEY_ISA
// (baseline|avx2|avx512), read once, at the first call; tests force a version
// with ScopedIsa. The tests compare each version with its reference and
// with the others: AVX2 and AVX-512 give the same bits, the baseline
// (without FMA) differs in the last bits of the Gabor features.
//
// SURVEY_X86_64_CLONES(...) marks a function for compiler-generated clones
// (target_clones) on x86-64, chosen by the CPU alone; elsewhere it is empty.
#pragma once

#include <atomic>

#if defined(__x86_64__) && defined(__GNUC__)
#define SURVEY_X86_64 1
#define SURVEY_TARGET_AVX512 __attribute__((target("arch=x86-64-v4")))
#define SURVEY_TARGET_AVX2 __attribute__((target("arch=x86-64-v3")))
#define SURVEY_X86_64_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define SURVEY_X86_64 0
#define SURVEY_X86_64_CLONES
#endif

namespace survey {

enum class Isa : int { kBaseline = 0, kAvx2 = 1, kAvx512 = 2 };

// "baseline", "avx2", "avx512".
const char* IsaName(Isa isa);

// The best version this CPU runs (kBaseline off x86-64).
Isa CpuIsa();

namespace internal {
extern std::atomic<int> active_isa;  // -1 until the first ActiveIsa()
Isa InitActiveIsa();
}  // namespace internal

// The version the kernels run: min(CpuIsa(), SURVEY_ISA). Throws OptionError
// (once, at the first call) when SURVEY_ISA holds another value. A relaxed
// atomic load after the first call.
inline Isa ActiveIsa() {
  const int v = internal::active_isa.load(std::memory_order_relaxed);
  return v >= 0 ? static_cast<Isa>(v) : internal::InitActiveIsa();
}

// The version of `kernel` to run now: SURVEY_ISA_PICK(Foo) is FooAvx512,
// FooAvx2 or FooBaseline as ActiveIsa() says (only FooBaseline off x86-64),
// so a dispatcher is one line: void Foo(a) { SURVEY_ISA_PICK(Foo)(a); }
template <typename F>
inline F* PickForIsa(F* avx512, F* avx2, F* baseline) {
  switch (ActiveIsa()) {
    case Isa::kAvx512:
      return avx512;
    case Isa::kAvx2:
      return avx2;
    case Isa::kBaseline:
      break;
  }
  return baseline;
}
#if SURVEY_X86_64
#define SURVEY_ISA_PICK(kernel) \
  (::survey::PickForIsa(kernel##Avx512, kernel##Avx2, kernel##Baseline))
#else
#define SURVEY_ISA_PICK(kernel) (kernel##Baseline)
#endif

// For tests: runs the kernels' `isa` version until destroyed, then restores
// the previous one. Throws OptionError if the CPU does not support `isa`.
// Process-wide: not for use while other threads run kernels.
class ScopedIsa {
 public:
  explicit ScopedIsa(Isa isa);
  ~ScopedIsa();
  ScopedIsa(const ScopedIsa&) = delete;
  ScopedIsa& operator=(const ScopedIsa&) = delete;

 private:
  Isa previous_;
};

}  // namespace survey

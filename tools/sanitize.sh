#!/usr/bin/env bash
# The whole test suite under AddressSanitizer and UBSan (README, "Fuzzing
# and sanitizers"): configures build-asan/ with -DSURVEY_SANITIZE=ON (gcc,
# -O2), builds everything and runs ctest there. Any sanitizer report fails
# the test that hit it (UBSan reports are made fatal here). Run it before
# each release; it is a full second build, so CI does not.
# Usage: tools/sanitize.sh [--jobs J] [CTEST_ARGS...]   (e.g. -R Store)
# Exit status: ctest's (0 when every test passes), 3 if the build fails.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=2
if [ "${1:-}" = "--jobs" ]; then jobs="$2"; shift 2; fi
build=build-asan
mkdir -p "$build"
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
if ! cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DSURVEY_SANITIZE=ON -DSURVEY_WERROR=ON \
    -DSURVEY_BUILD_BENCHMARKS=OFF "${launcher[@]}" >"$build/configure.log" 2>&1 ||
   ! cmake --build "$build" -j"$jobs" >"$build/build.log" 2>&1; then
  tail -20 "$build/configure.log" "$build/build.log" 2>/dev/null >&2
  echo "sanitize.sh: build failed (logs: $build/configure.log, $build/build.log)" >&2
  exit 3
fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/tools/lsan.supp}"
ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 3600 "$@"

#!/usr/bin/env bash
# Fuzzing (tests/fuzz/README.md): builds the libFuzzer targets with clang in
# build-fuzz/ (every library with ASan, UBSan and coverage) and runs each for
# SECONDS on its committed seed corpus, one target at a time. New inputs go
# to build-fuzz/corpus/<target>/ (tests/fuzz/corpus/ is never written);
# a crash, a sanitizer report, a leak, a finding or an input slower than
# 10 s stops that target and leaves the input in build-fuzz/artifacts/<target>/.
#
# Usage: tools/fuzz.sh [--seconds N] [--jobs J] [TARGET...]
#   --seconds N  run time per target (default 30)
#   --jobs J     build parallelism (default 2)
#   TARGET       names as in tests/fuzz (spline_blob, model_yaml, ...);
#                default all
# Exit status: 0 no finding, 1 a target found something, 2 usage, 3 build.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=30
jobs=2
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
if [ ${#targets[@]} -eq 0 ]; then
  for dir in tests/fuzz/corpus/*/; do targets+=("$(basename "$dir")"); done
fi
for t in "${targets[@]}"; do
  if [ ! -f "tests/fuzz/${t}_fuzz.cc" ]; then
    echo "fuzz.sh: no target $t (tests/fuzz/${t}_fuzz.cc)" >&2
    exit 2
  fi
done

build=build-fuzz
mkdir -p "$build"
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
if ! cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ \
    -DSURVEY_FUZZ=ON -DSURVEY_BUILD_BENCHMARKS=OFF "${launcher[@]}" >"$build/configure.log" 2>&1 ||
   ! cmake --build "$build" -j"$jobs" --target "${targets[@]/%/_fuzz}" >"$build/build.log" 2>&1; then
  tail -20 "$build/configure.log" "$build/build.log" 2>/dev/null >&2
  echo "fuzz.sh: build failed (logs: $build/configure.log, $build/build.log)" >&2
  exit 3
fi

status=0
for t in "${targets[@]}"; do
  mkdir -p "$build/corpus/$t" "$build/artifacts/$t"
  log="$build/fuzz_$t.log"
  if UBSAN_OPTIONS=print_stacktrace=1 "$build/tests/fuzz/${t}_fuzz" \
      -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$build/artifacts/$t/" "$build/corpus/$t" "tests/fuzz/corpus/$t" \
      >"$log" 2>&1; then
    result=ok
  else
    result="FOUND (input in $build/artifacts/$t/, log $log)"
    status=1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
  printf 'fuzz %-18s %10s executions in %ss, %s: %s\n' "$t" "${runs:-?}" "$seconds" \
    "${cov:-cov: ?}" "$result"
done
exit $status

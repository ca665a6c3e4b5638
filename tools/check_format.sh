#!/usr/bin/env bash
# Checks that the C++ sources git tracks are formatted as .clang-format says
# (clang-format from tools/install_deps.sh). Lists the files that are not and
# exits 1; exits 0 when all are. Usage: tools/check_format.sh [FILE...]
# (default: every tracked *.h and *.cc). To fix: clang-format -i FILE...
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v clang-format >/dev/null; then
  echo "check_format: clang-format not found (bash tools/install_deps.sh)" >&2
  exit 2
fi
if [ $# -gt 0 ]; then
  files=("$@")
else
  mapfile -t files < <(git ls-files '*.h' '*.cc')
fi
bad=()
for f in "${files[@]}"; do
  if ! clang-format --dry-run --Werror "$f" >/dev/null 2>&1; then bad+=("$f"); fi
done
if [ ${#bad[@]} -gt 0 ]; then
  echo "check_format: ${#bad[@]} of ${#files[@]} files differ from clang-format ($(clang-format --version)):"
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
echo "check_format: ${#files[@]} files formatted"

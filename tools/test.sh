#!/usr/bin/env bash
# The test command: installs, builds and runs the whole test suite.
# Real-imagery tests read ../shared/data (or $SURVEY_DATA_DIR) and are skipped
# with a message when it is absent. Arguments go to CMake's configure step
# (e.g. -DSURVEY_WERROR=ON, as CI runs it).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh "$@"
cd build
ctest --output-on-failure -j"$(nproc)" --timeout 1200

#!/usr/bin/env bash
# Builds softgrasp (release preset) and runs every test with ctest.
# Usage (as root on Debian 12): ./scripts/test.sh [extra ctest arguments]
#   e.g. ./scripts/test.sh -L libfem      only the libfem tests
#        ./scripts/test.sh -LE slow       everything but the slow ones
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release --parallel "$(nproc)"
# Timing-sensitive tests carry RUN_SERIAL, so -j is safe for the rest.
ctest --preset release --parallel "$(nproc)" "$@"

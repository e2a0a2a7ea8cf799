#!/usr/bin/env bash
# Install what is missing, build, and run every test (unit, CLI end to end,
# Python reference cross-check, out-of-tree plugin against an install).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
BUILD_DIR=${CONFGATE_BUILD_DIR:-build}
ctest --test-dir "$BUILD_DIR" -j "${CONFGATE_JOBS:-$(nproc)}" --output-on-failure

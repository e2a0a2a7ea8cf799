#!/usr/bin/env bash
# Install what is missing, build, and run every test (unit, CLI end to end,
# Python reference cross-check, out-of-tree plugin against an install).
# One line per stage; the build's output is in ${CONFGATE_LOG:-/tmp/confgate-build.log}.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib/stages.sh
export CONFGATE_LOG
bash scripts/bootstrap.sh
BUILD_DIR=${CONFGATE_BUILD_DIR:-build}
JOBS=${CONFGATE_JOBS:-$(nproc)}
stage_shown "running the tests (ctest -j $JOBS, about 10 min on 2 cores)" -- \
  ctest --test-dir "$BUILD_DIR" -j "$JOBS" --output-on-failure

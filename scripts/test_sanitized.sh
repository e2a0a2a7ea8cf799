#!/usr/bin/env bash
# Builds everything with AddressSanitizer + UndefinedBehaviorSanitizer into
# build-asan/ and runs the unit tests and the CLI end-to-end tests under them.
# UB aborts the run (-fno-sanitize-recover=all). Leak checking is off: the
# third-party libraries (Fast DDS, OpenCV) keep process-lifetime singletons
# that LeakSanitizer reports, which are not findings in confgate.
set -euo pipefail
cd "$(dirname "$0")/.."
export CONFGATE_BUILD_DIR=build-asan CONFGATE_BUILD_TYPE=RelWithDebInfo
export CONFGATE_CMAKE_ARGS="-DCONFGATE_SANITIZE=address,undefined -DCONFGATE_BUILD_BENCHMARKS=OFF"
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
bash scripts/bootstrap.sh
# Unit tests, the CLI/plugin tests and plugin isolation in a live node; the
# timing-bound DDS process tests (kill, lossy link, netns, peers, security)
# run in the plain build.
ctest --test-dir build-asan -j "${CONFGATE_JOBS:-$(nproc)}" --output-on-failure \
  -E "^(cli\.node|bench\.|faults\.kill|faults\.lossy_link|net\.|interop\.|security\.)"

#!/usr/bin/env bash
# Builds what the tests run into build-asan/ with AddressSanitizer +
# UndefinedBehaviorSanitizer and runs the unit tests and the CLI end-to-end
# tests under them. UB aborts the run (-fno-sanitize-recover=all). Leak
# checking is off: the third-party libraries (Fast DDS, OpenCV) keep
# process-lifetime singletons that LeakSanitizer reports, which are not
# findings in confgate.
# CONFGATE_DEFAULT_DATASET_FROM=DIR (a plain build's share/confgate of the same
# sources, as .ci/run passes) copies the default dataset instead of simulating
# and training it again.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib/stages.sh
export CONFGATE_LOG
export CONFGATE_BUILD_DIR=build-asan CONFGATE_BUILD_TYPE=RelWithDebInfo
export CONFGATE_CMAKE_ARGS="-DCONFGATE_SANITIZE=address,undefined -DCONFGATE_BUILD_BENCHMARKS=OFF -DCONFGATE_DEFAULT_DATASET_FROM=${CONFGATE_DEFAULT_DATASET_FROM:-}"
# What the tests below run; the DDS process peers and the bench commands are
# for the tests that run in the plain build only.
export CONFGATE_BUILD_TARGETS="confgate confgate_default_dataset confgate_unit_tests confgate_dds_tests confgate_ros_tests"
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
bash scripts/bootstrap.sh
JOBS=${CONFGATE_JOBS:-$(nproc)}
# Unit tests, the CLI/plugin tests and plugin isolation in a live node. The
# timing-bound DDS process tests (kill, lossy link, netns, peers, security)
# run in the plain build, and so do the checks of source text alone
# (formatting, .msg against IDL), which no build changes.
stage_shown "running the tests under ASan + UBSan (ctest -j $JOBS)" -- \
  ctest --test-dir build-asan -j "$JOBS" --output-on-failure \
  -E "^(cli\.node|bench\.|faults\.kill|faults\.lossy_link|net\.|interop\.|security\.|style\.|idl\.)"

#!/usr/bin/env bash
# Builds with ThreadSanitizer into build-tsan/ and runs the decision engine,
# GateCore and escalation unit tests under it. Not part of CI.
#
# CONFGATE_TSAN_NODES=1 adds the tests that run real nodes (the gate stage's
# DDS listener, worker, status thread and watchdog; the consumer; respawn).
# With Debian's Fast DDS 2.9, which is not instrumented, those report races
# inside libfastrtps itself (its shared-memory segments written by other
# processes, std::string copies it makes under locks TSan cannot see), so they
# are for reading, not for a pass/fail gate. tests/tsan.supp holds only the
# suppressions that name third-party code.
set -euo pipefail
cd "$(dirname "$0")/.."
export CONFGATE_BUILD_DIR=build-tsan CONFGATE_BUILD_TYPE=RelWithDebInfo
export CONFGATE_CMAKE_ARGS="-DCONFGATE_SANITIZE=thread -DCONFGATE_BUILD_BENCHMARKS=OFF"
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/tsan.supp"
bash scripts/bootstrap.sh
tests="^(GateCore|Escalator|DecisionEngine|SampleValidation|Replay)"
[ -n "${CONFGATE_TSAN_NODES:-}" ] && tests="$tests|^(cli\.node|faults\.plugin_isolation|faults\.respawn)"
ctest --test-dir build-tsan -j "${CONFGATE_JOBS:-$(nproc)}" --output-on-failure -R "$tests"

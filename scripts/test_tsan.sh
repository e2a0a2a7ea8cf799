#!/usr/bin/env bash
# Builds with ThreadSanitizer into build-tsan/ and runs the tests that
# exercise the gate stage's threads (DDS listener, per-namespace worker,
# status thread and watchdog, the consumer) and the supervisor: the GateCore
# and escalation unit tests, the node end to end, plugin isolation (hangs,
# timeouts, shutdown with a stuck worker) and respawn. Any race report fails
# the run. Fast DDS itself is not instrumented; tests/tsan.supp names the
# only reports that come from inside it.
set -euo pipefail
cd "$(dirname "$0")/.."
export CONFGATE_BUILD_DIR=build-tsan CONFGATE_BUILD_TYPE=RelWithDebInfo
export CONFGATE_CMAKE_ARGS="-DCONFGATE_SANITIZE=thread -DCONFGATE_BUILD_BENCHMARKS=OFF"
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/tsan.supp"
bash scripts/bootstrap.sh
ctest --test-dir build-tsan -j "${CONFGATE_JOBS:-$(nproc)}" --output-on-failure \
  -R "^(GateCore|Escalator|DecisionEngine|cli\.node|faults\.plugin_isolation|faults\.respawn)"

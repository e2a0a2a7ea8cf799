#!/usr/bin/env bash
# Builds the libFuzzer targets with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer into build-fuzz/, then runs each from its seed
# corpus (tests/fuzz/corpus/) with a fixed seed for a fixed number of runs
# (about 60 s each on this machine, capped at twice ${CONFGATE_FUZZ_SECONDS:-60} s),
# so a CI run is reproducible. The targets run ${CONFGATE_FUZZ_PARALLEL:-nproc}
# at a time, each on one core. CONFGATE_FUZZ_RANDOM=1 explores instead:
# a random seed for ${CONFGATE_FUZZ_SECONDS} s per target.
# New interesting inputs collect in build-fuzz/corpus/; crashes stop the run
# with the reproducer written to the current directory.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib/stages.sh
export CONFGATE_LOG
CONFGATE_PACKAGES_ONLY=1 bash scripts/bootstrap.sh
SECONDS_PER_TARGET=${CONFGATE_FUZZ_SECONDS:-60}
LAUNCHER=()
if command -v ccache > /dev/null && [ -z "${CONFGATE_NO_CCACHE:-}" ]; then
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD} CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1} CCACHE_MAXSIZE=${CCACHE_MAXSIZE:-8G}
  LAUNCHER=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
TARGETS=(csv config manifest engine mcap xcdr onnx_output yolo_output)
stage "configuring build-fuzz (clang, libFuzzer, ASan + UBSan)" -- \
  env CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCONFGATE_FUZZ=ON "${LAUNCHER[@]}" \
  -DCONFGATE_SANITIZE=fuzzer-no-link,address,undefined -DCONFGATE_BUILD_TESTS=OFF -DCONFGATE_BUILD_BENCHMARKS=OFF
stage_build "building the fuzz targets" build-fuzz -j "${CONFGATE_JOBS:-$(nproc)}" --target "${TARGETS[@]/#/fuzz_}"
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
declare -A RUNS=([csv]=250000 [config]=60000 [manifest]=250000 [engine]=200000 [mcap]=100000 [xcdr]=300000 [onnx_output]=1000000 [yolo_output]=300000)
# Bounds every target must keep: an input that takes 10 s (an alias bomb) or
# 1 GB is a finding. The MCAP reader must also never allocate 64 MB at once
# from an input of at most 64 KB (its chunks inflate to at most 1 MiB + 256x).
COMMON_BOUNDS=(-timeout=10 -rss_limit_mb=1024)
declare -A EXTRA=([mcap]="-malloc_limit_mb=64 -max_len=65536")

fuzz_one() {  # target: runs it, prints its summary; exit status 1 on a finding
  local target=$1 bound log="build-fuzz/fuzz_$1.log"
  mkdir -p "build-fuzz/corpus/$target"
  if [ -n "${CONFGATE_FUZZ_RANDOM:-}" ]; then
    bound=(-max_total_time="$SECONDS_PER_TARGET")
  else
    bound=(-seed=1 -runs="${RUNS[$target]}" -max_total_time=$((2 * SECONDS_PER_TARGET)))
  fi
  # shellcheck disable=SC2206  # EXTRA's words are options
  bound+=("${COMMON_BOUNDS[@]}" ${EXTRA[$target]:-})
  if ! "build-fuzz/bin/fuzz_$target" "${bound[@]}" -print_final_stats=1 \
      "build-fuzz/corpus/$target" "tests/fuzz/corpus/$target" > "$log" 2>&1; then
    tail -60 "$log"
    echo "fuzz_$target FAILED (log: $log)"
    return 1
  fi
  echo "fuzz_$target (${bound[*]}): $(grep -E '^Done' "$log" || echo 'done')"
}

run_fuzzers() {
  local parallel=${CONFGATE_FUZZ_PARALLEL:-$(nproc)} pids=() failed=0 target
  for target in "${TARGETS[@]}"; do
    fuzz_one "$target" &
    pids+=($!)
    if [ ${#pids[@]} -ge "$parallel" ]; then
      wait "${pids[0]}" || failed=1
      pids=("${pids[@]:1}")
    fi
  done
  for pid in "${pids[@]}"; do wait "$pid" || failed=1; done
  return $failed
}
stage_shown "fuzzing ${#TARGETS[@]} targets, ${CONFGATE_FUZZ_PARALLEL:-$(nproc)} at a time" -- run_fuzzers
echo "fuzzing: no crash, no sanitizer report"

#!/usr/bin/env bash
# Builds the libFuzzer targets with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer into build-fuzz/, then runs each from its seed
# corpus (tests/fuzz/corpus/) with a fixed seed for a fixed number of runs
# (about 60 s each on this machine, capped at twice ${CONFGATE_FUZZ_SECONDS:-60} s),
# so a CI run is reproducible. CONFGATE_FUZZ_RANDOM=1 explores instead:
# a random seed for ${CONFGATE_FUZZ_SECONDS} s per target.
# New interesting inputs collect in build-fuzz/corpus/; crashes stop the run
# with the reproducer written to the current directory.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh > /dev/null
SECONDS_PER_TARGET=${CONFGATE_FUZZ_SECONDS:-60}
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCONFGATE_FUZZ=ON \
  -DCONFGATE_SANITIZE=fuzzer-no-link,address,undefined -DCONFGATE_BUILD_TESTS=OFF -DCONFGATE_BUILD_BENCHMARKS=OFF \
  > build-fuzz.configure.log 2>&1 || { cat build-fuzz.configure.log; exit 1; }
cmake --build build-fuzz -j "${CONFGATE_JOBS:-$(nproc)}" --target fuzz_csv fuzz_config fuzz_manifest fuzz_engine fuzz_mcap fuzz_xcdr
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
declare -A RUNS=([csv]=250000 [config]=60000 [manifest]=250000 [engine]=200000 [mcap]=100000 [xcdr]=300000)
for target in csv config manifest engine mcap xcdr; do
  mkdir -p "build-fuzz/corpus/$target"
  if [ -n "${CONFGATE_FUZZ_RANDOM:-}" ]; then
    bound=(-max_total_time="$SECONDS_PER_TARGET")
  else
    bound=(-seed=1 -runs="${RUNS[$target]}" -max_total_time=$((2 * SECONDS_PER_TARGET)))
  fi
  echo "fuzz_$target: ${bound[*]}"
  log="build-fuzz/fuzz_$target.log"
  if ! "build-fuzz/bin/fuzz_$target" "${bound[@]}" -print_final_stats=1 \
      "build-fuzz/corpus/$target" "tests/fuzz/corpus/$target" > "$log" 2>&1; then
    tail -60 "$log"
    echo "fuzz_$target FAILED (log: $log)"
    exit 1
  fi
  grep -E "^Done|stat::number_of_executed_units" "$log" || true
done
echo "fuzzing: no crash, no sanitizer report"

#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan+UBSan) into build-fuzz/ and runs each for a
# bounded time on a copy of its seed corpus. A crash, leak, timeout or failed check stops
# that target and leaves the input in build-fuzz/findings/; save it under
# tests/fuzz/regressions/<endpoint>/ once fixed so corpus_replay_test keeps it fixed.
# Usage: tests/fuzz/run.sh [SECONDS_PER_TARGET]   (default 30, or QP_FUZZ_SECONDS)
set -uo pipefail
cd "$(dirname "$0")/../.."
seconds="${1:-${QP_FUZZ_SECONDS:-30}}"
build="${QP_FUZZ_BUILD_DIR:-build-fuzz}"
endpoints=(quadrangulate alternatives adjust transfer batch request)  # request: the API router
targets=()
for e in "${endpoints[@]}"; do targets+=("fuzz_$e"); done

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DQP_FUZZ=ON -DQP_BUILD_TESTS=OFF -DQP_BUILD_SERVER=OFF -DQP_BUILD_BENCHMARKS=OFF >"$build.cmake.log" 2>&1 ||
  { cat "$build.cmake.log"; echo "0 passed, 1 failed"; exit 1; }
cmake --build "$build" -j"${QP_JOBS:-2}" --target "${targets[@]}" ||
  { echo "0 passed, 1 failed"; exit 1; }

mkdir -p "$build/findings"
passed=0
failed=0
total_execs=0
for e in "${endpoints[@]}"; do
  work="$build/corpus/$e"
  mkdir -p "$work"
  cp -f tests/fuzz/corpus/"$e"/* "$work"/
  [ -d tests/fuzz/regressions/"$e" ] && cp -f tests/fuzz/regressions/"$e"/* "$work"/ 2>/dev/null
  log="$build/fuzz_$e.log"
  # -timeout: one input taking over 10 s is a finding (a hang); -rss_limit_mb bounds memory.
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "$build/bin/fuzz_$e" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
    -print_final_stats=1 -artifact_prefix="$build/findings/$e-" "$work" >"$log" 2>&1
  rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  execs=${execs:-0}
  total_execs=$((total_execs + execs))
  if [ $rc -eq 0 ]; then
    passed=$((passed + 1))
    echo "fuzz_$e: ${seconds}s, $execs executions, no finding"
  else
    failed=$((failed + 1))
    echo "FAIL: fuzz_$e (exit $rc) after $execs executions; input in $build/findings/"
    grep -E 'ERROR|bad answer|SUMMARY|runtime error' "$log" | head -20
  fi
done
echo "fuzzing: $total_execs executions in all"
echo "$passed passed, $failed failed"
[ $failed -eq 0 ]

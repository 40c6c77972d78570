#!/usr/bin/env bash
# Sanitizer runs, each in its own build folder.
#   tests/sanitize/run.sh asan   ASan+UBSan build (build-asan/): the whole ctest suite, the
#                                exhaustive sweep included, and the CLI suite
#   tests/sanitize/run.sh tsan   ThreadSanitizer build (build-tsan/): the concurrency and
#                                server tests
# Any sanitizer report fails the test that triggered it (halt_on_error / -fno-sanitize-recover).
set -euo pipefail
cd "$(dirname "$0")/../.."
mode="${1:?usage: tests/sanitize/run.sh asan|tsan}"
jobs="${QP_JOBS:-2}"
case "$mode" in
  asan)
    build=build-asan
    cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DQP_SANITIZE=ON -DQP_BUILD_BENCHMARKS=OFF >/dev/null
    cmake --build "$build" -j"$jobs"
    export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
    export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
    # Everything, but only the first shard of the N = 7 / 8 exhaustive decomposition sweeps:
    # under ASan each shard takes ~3 minutes, and the release build runs all of them.
    ctest --test-dir "$build" --output-on-failure -j"$jobs" -LE Benchmark \
      -E '^Decompose/(Seven|Eight)Sides\..*/[2-9]$'
    bash tests/cli/run.sh "$build/bin"
    ;;
  tsan)
    build=build-tsan
    cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DQP_SANITIZE_THREAD=ON -DQP_BUILD_BENCHMARKS=OFF >/dev/null
    # Only the suites that run threads: the concurrency tests and, when present, the server's.
    targets=(qp_reliability_tests)
    pattern='Concurrency\.'
    if [ -f server/CMakeLists.txt ]; then
      targets+=(qp_server_tests)
      pattern="$pattern|Server"
    fi
    cmake --build "$build" -j"$jobs" --target "${targets[@]}"
    export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$(pwd)/tests/sanitize/tsan.supp"
    ctest --test-dir "$build" --output-on-failure -j"$jobs" -R "$pattern"
    ;;
  *)
    echo "unknown mode $mode: use asan or tsan" >&2
    exit 2
    ;;
esac

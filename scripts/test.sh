#!/usr/bin/env bash
# Installs, builds, and runs every test: the GoogleTest suites through ctest (benchmarks
# excluded), then the command-line, integration, web editor, Blender add-on, security, load and
# scale-out suites, the fuzzers (bounded) and the sanitizer builds (see README, "Reliability and
# deployment").
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2 -LE Benchmark
bash tests/cli/run.sh build/bin
bash tests/integration/run.sh build/bin
bash tests/web/run.sh build/bin
bash tests/blender/run.sh build/bin
bash tests/security/run.sh build/bin
bash tests/load/run.sh build/bin
bash tests/load/fair.sh build/bin
bash tests/deploy/run.sh build/bin
bash tests/fuzz/run.sh "${QP_FUZZ_SECONDS:-30}"
bash tests/sanitize/run.sh tsan
bash tests/sanitize/run.sh asan

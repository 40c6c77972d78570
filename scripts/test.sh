#!/usr/bin/env bash
# Installs, builds, and runs every test: the GoogleTest suites through ctest (benchmarks
# excluded), then the command-line suites.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2 -LE Benchmark
bash tests/cli/run.sh build/bin
bash tests/integration/run.sh build/bin

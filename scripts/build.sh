#!/usr/bin/env bash
# Configures and builds quadpatch into build/ (Release, both cores). Extra CMake arguments
# are passed through, e.g. scripts/build.sh -DQP_BUILD_TESTS=OFF.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B "${QP_BUILD_DIR:-build}" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "${QP_BUILD_DIR:-build}" -j"${QP_JOBS:-2}"

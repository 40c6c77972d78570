#!/usr/bin/env bash
# Installs every Debian 12 package quadpatch needs to build, test and benchmark.
# Idempotent: apt-get leaves packages that are already installed as they are.
set -euo pipefail
packages=(
  build-essential cmake pkg-config git ca-certificates
  libcpp-httplib-dev nlohmann-json3-dev libopenmesh-dev libglpk-dev libeigen3-dev liblemon-dev
  libspdlog-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
  zlib1g-dev python3-jsonschema
  curl jq wrk clang-format iproute2
  chromium fonts-dejavu-core
  clang libclang-rt-14-dev nginx
  blender zip
)
# The browser test (tests/web) needs node >= 18 and npm. Debian 12's nodejs and npm give
# that; a machine that already has node with npm (e.g. a NodeSource nodejs, which conflicts
# with Debian's npm package) keeps it.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps.sh: run as root (it calls apt-get)" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends "${packages[@]}"

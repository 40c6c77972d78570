#!/usr/bin/env bash
# Installs every Debian 12 package quadpatch needs to build, test and benchmark.
# Idempotent: apt-get leaves packages that are already installed as they are.
set -euo pipefail
packages=(
  build-essential cmake pkg-config git ca-certificates
  libcpp-httplib-dev nlohmann-json3-dev libopenmesh-dev libglpk-dev libeigen3-dev
  libspdlog-dev libgtest-dev libgmock-dev libbenchmark-dev
  curl jq wrk clang-format
  clang libclang-rt-14-dev nginx
)
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps.sh: run as root (it calls apt-get)" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends "${packages[@]}"

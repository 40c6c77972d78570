#!/usr/bin/env bash
# The main job: install, build, and run quadpatch on an example patch.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
if [ -x build/bin/quadpatch-server ]; then
  exec build/bin/quadpatch-server --host 127.0.0.1 --port "${PORT:-8080}"
fi
build/bin/quadpatch 3 5 2 4 --obj build/example.obj
echo "wrote build/example.obj" >&2

#!/usr/bin/env bash
# Browser test of the web editor: a freshly built quadpatch-server on a free loopback port,
# Debian's headless Chromium driven by playwright-core (pinned in package-lock.json).
# Usage: tests/web/run.sh BIN_DIR [SCREENSHOT_DIR]   (screenshots default to build/web-screenshots)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
bin="$(cd "${1:-$root/build/bin}" && pwd)"
out="${2:-$root/build/web-screenshots}"
here="$root/tests/web"
if [ ! -x "$bin/quadpatch-server" ]; then
  echo "tests/web: $bin/quadpatch-server is missing (build with the server)" >&2
  echo "0 passed, 1 failed"
  exit 1
fi
# Reinstall only when the lock file changed since the last install.
if ! cmp -s "$here/package-lock.json" "$here/node_modules/.qp-installed-lock" 2>/dev/null; then
  (cd "$here" && npm ci --no-audit --no-fund --loglevel=error)
  cp "$here/package-lock.json" "$here/node_modules/.qp-installed-lock"
fi
rm -rf "$out"
mkdir -p "$out"
exec timeout 300 node "$here/editor_test.mjs" "$bin/quadpatch-server" "$root/web" "$out"

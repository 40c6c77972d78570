#!/usr/bin/env bash
# Browser tests of the web pages (the patch editor, the network page): a freshly built
# quadpatch-server on a free loopback port, Debian's headless Chromium driven by playwright-core
# (pinned in package-lock.json, with the three.js that web/vendor/three must equal).
# Usage: tests/web/run.sh BIN_DIR [SCREENSHOT_DIR] [TEST...]
#   (screenshots default to build/web-screenshots; tests default to editor and network)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
bin="$(cd "${1:-$root/build/bin}" && pwd)"
out="${2:-$root/build/web-screenshots}"
shift $(( $# > 2 ? 2 : $# ))
if [ $# -gt 0 ]; then tests=("$@"); else tests=(editor network); fi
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
passed=0 failed=0 status=0
for t in "${tests[@]}"; do
  log="$out/$t.log"
  set +e
  timeout 300 node "$here/${t}_test.mjs" "$bin/quadpatch-server" "$root/web" "$out" 2>&1 | tee "$log"
  rc=${PIPESTATUS[0]}
  set -e
  line="$(grep -E '^[0-9]+ passed, [0-9]+ failed$' "$log" | tail -1 || true)"
  if [ -z "$line" ]; then
    failed=$((failed + 1))
  else
    passed=$((passed + ${line%% passed*}))
    f="${line#*, }"
    failed=$((failed + ${f%% failed}))
  fi
  [ "$rc" -eq 0 ] || status=1
done
echo "tests/web (${tests[*]}):"
echo "$passed passed, $failed failed"
exit $status

#!/usr/bin/env bash
# The Python client and the Blender add-on against a freshly started quadpatch-server on a free
# loopback port: the client's unittest file with the system python3, then one headless Blender
# that enables the add-on from the tree, fills real holes and checks them, and installs the
# add-on from a zip of its folder (docs/blender.md).
# Usage: tests/blender/run.sh BIN_DIR [--docs DIR]   (every run prints the table of Grid Fill
#        and the add-on side by side, hole by hole (compare.py); --docs also writes
#        one SVG per fill into DIR)
set -uo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
bin="$(cd "${1:-$root/build/bin}" && pwd)"
shift || true
docs=()
if [ "${1:-}" = "--docs" ]; then docs=(--docs "$(mkdir -p "$2" && cd "$2" && pwd)"); fi
source "$root/tests/lib/server.sh"
server_suite_setup
if ! command -v blender >/dev/null 2>&1; then
  echo "tests/blender: blender is not installed (scripts/install-deps.sh installs it)" >&2
  echo "0 passed, 1 failed"
  exit 1
fi
start_server_or_fail "$tmp/server.log" "$bin/quadpatch-server"
url="http://127.0.0.1:$server_port"
dead_url="http://127.0.0.1:$(free_port)"
started=$(date +%s%N)

QUADPATCH_URL="$url" QUADPATCH_DEAD_URL="$dead_url" python3 "$root/tests/blender/client_test.py" \
  >"$tmp/client.log" 2>&1
client_rc=$?
grep -v '^\.*$' "$tmp/client.log" | grep -v '^Ran \|^OK$\|^-*$' || true

(cd "$root/clients/blender" && zip -qr "$tmp/quadpatch_blender.zip" quadpatch_blender \
  -x '*/__pycache__/*')
# Blender's user folders in $tmp: the zip installs there, nothing touches the real profile.
export BLENDER_USER_CONFIG="$tmp/blender/config" BLENDER_USER_SCRIPTS="$tmp/blender/scripts"
timeout 300 blender -b --factory-startup -noaudio --python-exit-code 1 \
  --python "$root/tests/blender/fill_test.py" -- --url "$url" --dead-url "$dead_url" \
  --addons "$root/clients/blender" --zip "$tmp/quadpatch_blender.zip" "${docs[@]}" \
  >"$tmp/blender.log" 2>&1
blender_rc=$?
grep -E '^(FAIL|FIGURE|Traceback|  File|[A-Za-z]+Error|\|)|passed, ' "$tmp/blender.log" || true
if [ "$blender_rc" -ne 0 ] && ! grep -q ' passed, ' "$tmp/blender.log"; then tail -20 "$tmp/blender.log"; fi

# Registered by a script (import, register()), in a Blender of its own: no add-on entry.
QUADPATCH_URL="$url" timeout 120 blender -b --factory-startup -noaudio --python-exit-code 1 \
  --python "$root/tests/blender/register_test.py" -- --addons "$root/clients/blender" \
  --dead-url "$dead_url" >"$tmp/register.log" 2>&1
register_rc=$?
grep -E '^(FAIL|Traceback|  File|[A-Za-z]+Error)|passed, ' "$tmp/register.log" || true
if [ "$register_rc" -ne 0 ] && ! grep -q ' passed, ' "$tmp/register.log"; then
  tail -20 "$tmp/register.log"
fi

passed=0
failed=0
for log in "$tmp/client.log" "$tmp/blender.log" "$tmp/register.log"; do
  line=$(grep -E '^[0-9]+ passed, [0-9]+ failed$' "$log" | tail -1)
  if [ -z "$line" ]; then
    failed=$((failed + 1))
    continue
  fi
  passed=$((passed + ${line%% passed*}))
  f=${line##*passed, }
  failed=$((failed + ${f%% failed}))
done
[ "$client_rc" -eq 0 ] || [ "$failed" -gt 0 ] || failed=1
[ "$blender_rc" -eq 0 ] || [ "$failed" -gt 0 ] || failed=1
[ "$register_rc" -eq 0 ] || [ "$failed" -gt 0 ] || failed=1
echo "tests/blender wall time: $((($(date +%s%N) - started) / 1000000)) ms after the server started"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]

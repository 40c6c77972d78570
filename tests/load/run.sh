#!/usr/bin/env bash
# Load and soak test: starts quadpatch-server on a loopback port, runs wrk with a mix of
# valid and invalid requests (mix.lua) for a bounded time, and fails on any 5xx, any socket
# error or timeout, or resident memory that keeps growing. Reports throughput and p99.
# Usage: tests/load/run.sh [BIN_DIR]   (default build/bin)
# Knobs: QP_LOAD_SECONDS (soak length, default 20), QP_LOAD_CONNECTIONS (default 8).
# The server listens on a free loopback port picked at run time.
set -uo pipefail
cd "$(dirname "$0")/../.."
bin="${1:-build/bin}"
seconds="${QP_LOAD_SECONDS:-20}"
connections="${QP_LOAD_CONNECTIONS:-8}"
source tests/lib/check.sh
source tests/lib/server.sh
server_suite_setup
rss_kb() { awk '/^VmRSS/ {print $2}' "/proc/$server_pid/status"; }
value() { awk -v k="$1" '$1 == k {print $2}' "$2"; }

SPDLOG_LEVEL=warn start_server_or_fail "$tmp/server.log" "$bin/quadpatch-server" \
  --host 127.0.0.1 --threads 8
port=$server_port
url="http://127.0.0.1:$port"
# Warm-up: worker threads, allocator arenas and the catalogue reach their steady size.
wrk -t2 -c"$connections" -d3s --timeout 10s -s tests/load/mix.lua "$url" >"$tmp/warmup.out" 2>&1
rss_start=$(rss_kb)

# The soak, sampling resident memory every second.
wrk -t2 -c"$connections" -d"${seconds}s" --timeout 10s -s tests/load/mix.lua "$url" >"$tmp/soak.out" 2>&1 &
wrk_pid=$!
: >"$tmp/rss"
while kill -0 "$wrk_pid" 2>/dev/null; do
  rss_kb >>"$tmp/rss"
  sleep 1
done
wait "$wrk_pid"
wrk_rc=$?
rss_end=$(rss_kb)
out="$tmp/soak.out"
cat "$out"

check "wrk ran" test "$wrk_rc" -eq 0
check "requests were answered" test "$(value requests "$out")" -gt 100
check "valid requests succeeded" test "$(value status_2xx "$out")" -gt 0
check "invalid requests got 4xx" test "$(value status_4xx "$out")" -gt 0
check "no 5xx" test "$(value status_5xx "$out")" -eq 0
check "no other statuses" test "$(value status_other "$out")" -eq 0
for e in connect read write timeout; do
  check "no $e errors" test "$(value "errors_$e" "$out")" -eq 0
done
# Memory: the second half of the soak may not sit above the start by more than 8 MB + 10 %
# (steady state here moves by a few hundred KB; LeakSanitizer in the ASan run catches the
# small leaks this cannot).
half=$(($(wc -l <"$tmp/rss") / 2))
rss_late=$(tail -n +"$((half + 1))" "$tmp/rss" | sort -n | tail -1)
limit=$((rss_start + rss_start / 10 + 8192))
echo "rss_kb start $rss_start late_max ${rss_late:-0} end $rss_end limit $limit"
check "resident memory does not grow" test "${rss_late:-0}" -le "$limit" -a "$rss_end" -le "$limit"
check "server still healthy" curl -sf "$url/healthz" -o /dev/null
check "server still running" kill -0 "$server_pid"

echo "load: throughput $(value throughput "$out") req/s, p99 $(value p99_ms "$out") ms," \
  "$(value requests "$out") requests, $connections connections, ${seconds}s"
finish

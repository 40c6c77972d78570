#!/usr/bin/env bash
# HTTP load benchmark: requests per second and p50/p99 latency of POST /v1/quadrangulate
# for (8,6,4,10) with 1 and 64 connections, against the built server on a loopback port.
# Usage: bench/load.sh [BIN_DIR] [SECONDS]   (needs wrk; prints a Markdown table)
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-build/bin}/quadpatch-server"
duration="${2:-10}"
command -v wrk >/dev/null || { echo "wrk is not installed (Debian package wrk)" >&2; exit 1; }
tmp=$(mktemp -d)
server_pid=""
cleanup() {
  if [ -n "$server_pid" ]; then kill -TERM "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT

# start THREADS: a server on a free loopback port with this many HTTP workers; sets $url.
start() {
  "$bin" --host 127.0.0.1 --port 0 --threads "$1" --log-level "${QP_BENCH_LOG_LEVEL:-warn}" \
    >"$tmp/server.log" 2>&1 &
  server_pid=$!
  # The listening line is logged at info; at warn we find the port from the socket table.
  local port=""
  for _ in $(seq 1 100); do
    port=$(ss -Hltnp 2>/dev/null | awk -v pid="pid=$server_pid," '$0 ~ pid { sub(/.*:/, "", $4); print $4 }' | head -1)
    [ -n "$port" ] && break
    sleep 0.05
  done
  [ -n "$port" ] || { echo "server did not start" >&2; cat "$tmp/server.log" >&2; exit 1; }
  url="http://127.0.0.1:$port"
}
stop() {
  kill -TERM "$server_pid"
  wait "$server_pid" || true
  server_pid=""
}

# run CONNECTIONS WRK_THREADS: one wrk run, one table row.
run() {
  local conns=$1 threads=$2
  wrk -t"$threads" -c"$conns" -d"${duration}s" --latency --timeout 10s -s bench/load.lua \
    "$url/v1/quadrangulate" >"$tmp/wrk.txt"
  local rps p50 p99 non200 total socket
  rps=$(awk '/^Requests\/sec:/ { print $2 }' "$tmp/wrk.txt")
  p50=$(awk '$1 == "50%" { print $2 }' "$tmp/wrk.txt")
  p99=$(awk '$1 == "99%" { print $2 }' "$tmp/wrk.txt")
  total=$(awk '/requests in/ { print $1 }' "$tmp/wrk.txt")
  non200=$(awk '/^non_200/ { print $2 }' "$tmp/wrk.txt")
  socket=$(awk '/Socket errors/ { sub(/.*Socket errors: /, ""); print }' "$tmp/wrk.txt")
  echo "| $conns | $server_threads | $rps | $p50 | $p99 | $total | ${non200:-?} | ${socket:-none} |"
}

echo "POST /v1/quadrangulate {\"sides\":[8,6,4,10]}, ${duration}s per row, $(nproc) cores, commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
echo "load average before: $(cut -d" " -f1-3 /proc/loadavg)"
echo
echo "| connections | server threads | requests/s | p50 | p99 | requests | non-200 | socket errors |"
echo "|---|---|---|---|---|---|---|---|"
# 128 is the default; 8 and 32 show what happens with fewer workers than connections.
for server_threads in 8 32 128; do
  start "$server_threads"
  curl -fsS -o /dev/null -H 'Content-Type: application/json' -d '{"sides":[8,6,4,10]}' "$url/v1/quadrangulate"
  run 1 1
  run 64 2
  stop
done
echo; echo "load average after: $(cut -d" " -f1-3 /proc/loadavg)"

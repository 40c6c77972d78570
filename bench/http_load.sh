#!/usr/bin/env bash
# HTTP load measurement on loopback only (bounded in time and requests):
#  1. wrk, POST /v1/quadrangulate (8,6,4,10) with positions, 64 connections, DURATION s;
#     then GET /healthz the same way: the ceiling of the HTTP layer on this machine now;
#  2. a 200-patch /v1/batch of the random set (bench_inputs.txt), timed REPS times;
#  3. the server's peak resident memory (VmHWM) after both.
# Usage: bench/http_load.sh [BIN_DIR] [extra server flags...]
# Env: PORT (default: a free loopback port), DURATION (default 10), CONNECTIONS (64), WRK_THREADS (2), REPS (20).
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-build/bin}"
shift || true
duration="${DURATION:-10}"
connections="${CONNECTIONS:-64}"
wrk_threads="${WRK_THREADS:-2}"
reps="${REPS:-20}"
host=127.0.0.1
source tests/lib/server.sh
server_suite_setup
if [ -n "${PORT:-}" ]; then
  SPDLOG_LEVEL=warn "$bin/quadpatch-server" --host "$host" --port "$PORT" "$@" >"$tmp/server.log" 2>&1 &
  server_pid=$!
  port=$PORT
  wait_healthy "$port" "$server_pid" || { cat "$tmp/server.log"; exit 1; }
else
  SPDLOG_LEVEL=warn start_server "$tmp/server.log" "$bin/quadpatch-server" --host "$host" "$@"
  port=$server_port
fi

# CPU seconds (user + system) the server has used so far.
server_cpu() {
  awk -v hz="$(getconf CLK_TCK)" '{printf "%.3f", ($14 + $15) / hz}' "/proc/$server_pid/stat"
}

cat >"$tmp/post.lua" <<'EOF'
wrk.method = "POST"
wrk.body = '{"sides":[8,6,4,10]}'
wrk.headers["Content-Type"] = "application/json"
EOF
echo "== wrk: POST /v1/quadrangulate (8,6,4,10), $connections connections, ${duration}s"
cpu0=$(server_cpu)
wrk -t"$wrk_threads" -c"$connections" -d"${duration}s" --latency -s "$tmp/post.lua" \
  "http://$host:$port/v1/quadrangulate" | tee "$tmp/wrk.txt"
cpu1=$(server_cpu)
requests=$(awk '/requests in/ {print $1}' "$tmp/wrk.txt")
# Server CPU per request, and the rate two fully available cores would sustain at that cost
# (the machine is shared, so the measured rate depends on what else runs).
awk -v a="$cpu0" -v b="$cpu1" -v r="$requests" 'BEGIN {
  c = (b - a) / r; printf "server CPU per request %.1f us; 2 cores at that cost: %.0f requests/s\n", c * 1e6, 2 / c }'

echo "== wrk: GET /healthz (the HTTP layer's ceiling), $connections connections, ${duration}s"
wrk -t"$wrk_threads" -c"$connections" -d"${duration}s" --latency "http://$host:$port/healthz" |
  tee "$tmp/wrk_healthz.txt"
awk -v q="$(awk '/Requests\/sec/ {print $2}' "$tmp/wrk.txt")" '/Requests\/sec/ {
  printf "quadrangulate %.0f requests/s against /healthz %.0f (%.0f %%)\n", q, $2, 100 * q / $2 }' \
  "$tmp/wrk_healthz.txt"
cpu1=$(server_cpu)

# The random set as one batch body.
awk '/^# random200/{on=1; next} /^#/{on=0} on && NF {line=$0; gsub(/ +/, ",", line); printf "%s{\"sides\":[%s]}", (n++ ? "," : ""), line}' \
  bench/bench_inputs.txt | sed 's/^/{"requests":[/; s/$/]}/' >"$tmp/batch.json"
count=$(jq '.requests | length' "$tmp/batch.json")
echo "== /v1/batch of $count patches, $reps times (seconds per request)"
for _ in $(seq 1 "$reps"); do
  curl -sS -o "$tmp/batch.out" -w '%{time_total}\n' -H 'Content-Type: application/json' \
    --data-binary @"$tmp/batch.json" "http://$host:$port/v1/batch"
done | sort -n >"$tmp/batch_times.txt"
cpu2=$(server_cpu)
awk -v a="$cpu1" -v b="$cpu2" -v r="$reps" 'BEGIN { printf "server CPU per batch %.1f ms\n", (b - a) / r * 1e3 }'
results=$(jq '.results | length' "$tmp/batch.out")
errors=$(jq '[.results[] | select(has("error"))] | length' "$tmp/batch.out")
echo "results $results, errors $errors"
echo "batch min $(head -1 "$tmp/batch_times.txt") s, median $(sed -n "$(((reps + 1) / 2))p" "$tmp/batch_times.txt") s, max $(tail -1 "$tmp/batch_times.txt") s"
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "== server memory"
grep -E 'VmHWM|VmRSS' "/proc/$server_pid/status"

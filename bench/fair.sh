#!/usr/bin/env bash
# Fair admission benchmark, loopback only, bounded in time:
#  1. unloaded latency of every route (wrk, 1 connection, ROUTE_SECONDS each), this build and,
#     when given, a baseline build alternately, in the same run;
#  2. heavy clients alone: 16 connections flooding the 16-sided patch with sides of 125;
#  3. the same with 4 connections sending (8,6,4,10): small-request p50/p99 and heavy
#     completions per second (to compare with 2);
#  4. with a baseline build: 3 again against it (the small requests' latency before).
# Usage: bench/fair.sh [BIN_DIR] [BASELINE_BIN_DIR] [extra server flags...]
# Env: DURATION (seconds of 2 and 3, default 60), ROUTE_SECONDS (default 5), PARTS (default
# "routes mix": either or both). Prints Markdown.
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-build/bin}"
base_bin="${2:-}"
shift $(($# >= 2 ? 2 : $#)) || true
extra=("$@")
duration="${DURATION:-60}"
route_seconds="${ROUTE_SECONDS:-5}"
parts="${PARTS:-routes mix}"
source tests/lib/server.sh
server_suite_setup
value() { awk -v k="$1" '$1 == k {print $2}' "$2"; }
heavy_body='{"sides":[125,125,125,125,125,125,125,125,125,125,125,125,125,125,125,125]}'
small_body='{"sides":[8,6,4,10]}'
choice='"sides":[8,6,4,10],"pattern":{"id":1,"permutation":3,"variables":{"p0":1,"p1":2,"p2":2,"p3":3,"x":3}}'

start() {  # start BIN_DIR: a fresh server; sets url
  SPDLOG_LEVEL=warn start_server "$tmp/server.log" "$1/quadpatch-server" --host 127.0.0.1 \
    ${extra[@]+"${extra[@]}"} \
    || { echo "server did not start" >&2; exit 1; }
  url="http://127.0.0.1:$server_port"
}
stop() {  # at once: queued heavy requests would otherwise be computed before a graceful exit
  kill -KILL "$server_pid" 2>/dev/null || true
  wait "$server_pid" 2>/dev/null || true
  server_pid=
}

echo "commit $(git rev-parse --short HEAD 2>/dev/null || echo '?'), $(nproc) cores," \
  "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo

# 1. Unloaded latency of every route.
routes=(
  "GET /healthz -"
  "GET /v1/patterns -"
  "GET /openapi.json -"
  "GET / -"
  "POST /v1/quadrangulate $small_body"
  "POST /v1/quadrangulate?format=obj {\"sides\":[100,100,100,100]}"
  "POST /v1/alternatives $small_body"
  "POST /v1/adjust {$choice,\"variable\":\"p0\",\"direction\":\"increase\"}"
  "POST /v1/transfer {$choice,\"from\":\"p0\",\"to\":\"p2\"}"
  "POST /v1/batch {\"requests\":[{\"sides\":[3,5,2,4]},{\"sides\":[2,2]},{\"sides\":[5,5,5,5]}]}"
)
builds=("$bin")
[ -n "$base_bin" ] && builds+=("$base_bin")
[[ " $parts " == *" routes "* ]] || routes=()
echo "| route | build | requests/s | p50 ms | p99 ms | non-2xx |"
echo "|---|---|---|---|---|---|"
for r in "${routes[@]}"; do
  method=${r%% *}
  rest=${r#* }
  path=${rest%% *}
  body=${rest#* }
  [ "$body" = - ] && body=
  for b in "${builds[@]}"; do
    start "$b"
    QP_METHOD=$method QP_BODY=$body wrk -t1 -c1 -d1s -s bench/route.lua "$url$path" >/dev/null  # warm-up
    QP_METHOD=$method QP_BODY=$body wrk -t1 -c1 -d"${route_seconds}s" -s bench/route.lua \
      "$url$path" >"$tmp/route.out"
    stop
    label=$([ "$b" = "$bin" ] && echo this || echo baseline)
    echo "| $method ${path%%\?*}$([[ $path == *\?* ]] && echo "?${path#*\?}") | $label | $(value throughput "$tmp/route.out") |" \
      "$(value p50_ms "$tmp/route.out") | $(value p99_ms "$tmp/route.out") | $(value non_2xx "$tmp/route.out") |"
  done
done
echo

# mix BIN_DIR SMALL(0|1): heavy flood for DURATION (+4 s around the small clients); sets
# $tmp/heavy.out and $tmp/small.out.
mix() {
  start "$1"
  QP_FAIR_BODY="$heavy_body" wrk -t1 -c16 -d"$((duration + 4))s" --timeout 30s \
    -s tests/load/fair.lua "$url" >"$tmp/heavy.out" 2>&1 &
  local heavy=$!
  : >"$tmp/small.out"
  if [ "$2" = 1 ]; then
    sleep 2
    QP_FAIR_BODY="$small_body" wrk -t1 -c4 -d"${duration}s" --timeout 30s \
      -s tests/load/fair.lua "$url" >"$tmp/small.out" 2>&1
  fi
  wait "$heavy"
  curl -s "$url/metrics" >"$tmp/metrics"
  stop
}
row() {  # row LABEL
  echo "| $1 | $(value p50_ms "$tmp/small.out") | $(value p99_ms "$tmp/small.out") |" \
    "$(value max_ms "$tmp/small.out") | $(value throughput "$tmp/small.out") |" \
    "$(value status_2xx "$tmp/heavy.out") | $(value ok_throughput "$tmp/heavy.out") |" \
    "$(value status_503_deadline "$tmp/heavy.out") | $(value status_other_5xx "$tmp/heavy.out")$(value status_other_5xx "$tmp/small.out") |"
}
if [[ " $parts " != *" mix "* ]]; then
  echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
  exit 0
fi
echo "Heavy: 16 connections, 16 x 125 for $((duration + 4)) s; small: 4 connections, (8,6,4,10) for $duration s from 2 s in."
echo
echo "| run | small p50 ms | small p99 ms | small max ms | small req/s | heavy done | heavy done/s | heavy 503 deadline | other 5xx |"
echo "|---|---|---|---|---|---|---|---|---|"
mix "$bin" 0
row "this build, heavy alone"
mix "$bin" 1
row "this build, heavy + small"
grep -E '^qp_(admission_rejected_total|deadline_exceeded_total)' "$tmp/metrics" | sed 's/^/    /' >"$tmp/metrics.txt"
if [ -n "$base_bin" ]; then
  mix "$base_bin" 1
  row "baseline, heavy + small"
fi
echo
echo "this build's counters after the mixed run:"
cat "$tmp/metrics.txt"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"

#!/usr/bin/env bash
# Fair admission under heavy load: 16 connections flood POST /v1/quadrangulate with
# the 16-sided patch with sides of 125 (2,000 edges, the most --max-total allows) while 4
# connections send (8,6,4,10). Fails if a small request's p99 latency is over the larger of
# 250 ms and half the time one heavy request takes alone on this machine now (first-come
# first-served makes a small request wait for heavy ones: seconds), or if any answer is a 5xx
# other than the documented 503 deadline_exceeded with Retry-After, or on socket errors; and
# checks that heavy requests still get cores. Server with its defaults; wall time about 25 s.
# Usage: tests/load/fair.sh [BIN_DIR]   (default build/bin)
# Knobs: QP_FAIR_SECONDS (small-client run, default 10), QP_FAIR_P99_MS (the floor, default 250).
set -uo pipefail
cd "$(dirname "$0")/../.."
bin="${1:-build/bin}"
seconds="${QP_FAIR_SECONDS:-10}"
limit_ms="${QP_FAIR_P99_MS:-250}"
source tests/lib/check.sh
source tests/lib/server.sh
server_suite_setup
value() { awk -v k="$1" '$1 == k {print $2}' "$2"; }
heavy_body='{"sides":[125,125,125,125,125,125,125,125,125,125,125,125,125,125,125,125]}'
small_body='{"sides":[8,6,4,10]}'

SPDLOG_LEVEL=warn start_server_or_fail "$tmp/server.log" "$bin/quadpatch-server" --host 127.0.0.1
url="http://127.0.0.1:$server_port"

# One heavy request alone: how long the work a small request must not wait for takes here now.
heavy_alone_ms=$(curl -s -o /dev/null -w '%{time_total}' -H 'Content-Type: application/json' \
  -d "$heavy_body" "$url/v1/quadrangulate" | awk '{printf "%d", $1 * 1000}')
limit_ms=$(awk -v f="$limit_ms" -v h="${heavy_alone_ms:-0}" 'BEGIN { print (h / 2 > f ? int(h / 2) : f) }')
echo "one heavy request alone: ${heavy_alone_ms} ms; small-request p99 limit ${limit_ms} ms"

# The heavy clients start first and fill every core they may take and the queue; the small
# clients run in the middle of that flood, which lasts long enough for the first heavy
# requests to finish on a busy two-core machine. wrk's timeout is above the 10 s deadline.
QP_FAIR_BODY="$heavy_body" wrk -t1 -c16 -d"$((seconds + 8))s" --timeout 30s \
  -s tests/load/fair.lua "$url" >"$tmp/heavy.out" 2>&1 &
heavy_pid=$!
sleep 2
QP_FAIR_BODY="$small_body" wrk -t1 -c4 -d"${seconds}s" --timeout 30s \
  -s tests/load/fair.lua "$url" >"$tmp/small.out" 2>&1
small_rc=$?
wait "$heavy_pid"
heavy_rc=$?
curl -s "$url/metrics" >"$tmp/metrics"
echo "== small (8,6,4,10), 4 connections"
grep -E '^[a-z_0-9]+ ' "$tmp/small.out"
echo "== heavy (16 x 125), 16 connections"
grep -E '^[a-z_0-9]+ ' "$tmp/heavy.out"
grep -E '^qp_(admission_(rejected_total|wait_seconds_(sum|count))|deadline_exceeded_total)' "$tmp/metrics"

check "wrk ran (small)" test "$small_rc" -eq 0
check "wrk ran (heavy)" test "$heavy_rc" -eq 0
check "small requests were answered" test "$(value requests "$tmp/small.out")" -gt 100
small_p99=$(value p99_ms "$tmp/small.out")
check "small-request p99 ${small_p99} ms <= ${limit_ms} ms" \
  awk -v p="$small_p99" -v l="$limit_ms" 'BEGIN { exit !(p != "" && p <= l) }'
check "every small request succeeded" test "$(value status_2xx "$tmp/small.out")" -eq "$(value requests "$tmp/small.out")"
# Heavy requests are not starved: some get cores (how many then finish within the deadline
# depends on how busy the machine is; fair.sh prints it, bench/fair.sh measures it).
heavy_waits=$(awk '$1 == "qp_admission_wait_seconds_count{lane=\"heavy\"}" {print $2}' "$tmp/metrics")
heavy_refused=$(awk '$1 == "qp_admission_rejected_total{lane=\"heavy\"}" {print $2}' "$tmp/metrics")
check "heavy requests got cores (${heavy_waits:-0} waited, ${heavy_refused:-0} refused)" \
  test "$((${heavy_waits:-0} - ${heavy_refused:-0}))" -gt 0
check "heavy requests were answered" test "$(value requests "$tmp/heavy.out")" -gt 0
for side in small heavy; do
  out="$tmp/$side.out"
  check "$side: no 5xx but 503 deadline_exceeded" test "$(value status_other_5xx "$out")" -eq 0
  check "$side: every 503 has Retry-After" test "$(value status_503_no_retry_after "$out")" -eq 0
  check "$side: no other statuses" test "$(value status_other "$out")" -eq 0
  for e in connect read write timeout; do
    check "$side: no $e errors" test "$(value "errors_$e" "$out")" -eq 0
  done
done
check "server still healthy" curl -sf "$url/healthz" -o /dev/null
check "internal handler never ran" grep -q '^qp_http_internal_errors_total 0$' "$tmp/metrics"
# wrk has gone, but the server would still compute the heavy requests it holds before a
# graceful stop (there is no cancellation when a client leaves): end it at once.
kill -KILL "$server_pid" 2>/dev/null
wait "$server_pid" 2>/dev/null
server_pid=

echo "fair: small p50 $(value p50_ms "$tmp/small.out") ms, p99 $small_p99 ms," \
  "$(value throughput "$tmp/small.out") req/s; heavy $(value status_2xx "$tmp/heavy.out") done," \
  "$(value status_503_deadline "$tmp/heavy.out") deadline 503s; ${seconds}s of small clients"
finish

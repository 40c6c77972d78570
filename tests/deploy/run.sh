#!/usr/bin/env bash
# Scale-out test on loopback: nginx (docker/nginx.conf, upstreams rewritten to local ports)
# in front of three quadpatch-server replicas started with the flags of docker/compose.yaml.
# wrk sends valid requests through nginx; mid-run replica 2 is killed with SIGKILL and later
# restarted on its port. Passes when clients saw no failed request (every answer 200, no
# socket error but for a response the kill cut after nginx had forwarded its header) and the
# restarted replica served traffic again.
# Needs root (nginx's default temp folders). Usage: tests/deploy/run.sh [BIN_DIR]
# Knob: QP_DEPLOY_SECONDS (default 16). nginx and the replicas get free loopback ports picked
# at run time.
set -uo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
bin="${1:-build/bin}"
bin=$(cd "$bin" && pwd)
seconds="${QP_DEPLOY_SECONDS:-16}"
connections=8  # wrk's; also the most responses the kill can cut
tmp=$(mktemp -d)
pids=(0 0 0)
nginx_pid=
cleanup() {
  for p in "${pids[@]}"; do [ "$p" != 0 ] && kill "$p" 2>/dev/null; done
  [ -n "$nginx_pid" ] && kill "$nginx_pid" 2>/dev/null
  wait 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
source tests/lib/check.sh
source tests/lib/server.sh
# Four distinct free ports: nginx, then the three replicas.
picked=()
while [ "${#picked[@]}" -lt 4 ]; do
  p=$(free_port) || { echo "FAIL: no free port"; exit 1; }
  [[ " ${picked[*]} " == *" $p "* ]] || picked+=("$p")
done
lb_port=${picked[0]}
ports=("${picked[1]}" "${picked[2]}" "${picked[3]}")
value() { awk -v k="$1" '$1 == k {print $2}' "$2"; }
fail_now() {
  echo "FAIL: $1"
  for f in "$tmp"/*.log; do echo "== $f"; tail -5 "$f"; done
  echo "$passed passed, $((failed + 1)) failed"
  exit 1
}
# The replica command line is the ENTRYPOINT of docker/Dockerfile (which compose.yaml and
# k8s/ run), with only the host, port and static folder moved to this machine.
mapfile -t entry < <(sed -n '/^ENTRYPOINT/,/\]/p' docker/Dockerfile | grep -o '"[^"]*"' | tr -d '"')
[ "${entry[0]:-}" = quadpatch-server ] || { echo "FAIL: no ENTRYPOINT in docker/Dockerfile"; exit 1; }
replica_args() {  # replica_args PORT: the ENTRYPOINT flags for this machine
  local k
  for ((k = 1; k < ${#entry[@]}; k++)); do
    case "${entry[$k]}" in
      --host) echo --host; echo 127.0.0.1; k=$((k + 1)) ;;
      --port) echo --port; echo "$1"; k=$((k + 1)) ;;
      --static-dir) echo --static-dir; echo "$root/web"; k=$((k + 1)) ;;
      *) echo "${entry[$k]}" ;;
    esac
  done
}
echo "replica flags (docker/Dockerfile ENTRYPOINT): $(replica_args PORT | tr '\n' ' ')"
start_replica() {  # start_replica INDEX (0-based)
  local i=$1
  mapfile -t args < <(replica_args "${ports[$i]}")
  SPDLOG_LEVEL=info "$bin/quadpatch-server" "${args[@]}" >>"$tmp/replica$((i + 1)).log" 2>&1 &
  pids[$i]=$!
}

for i in 0 1 2; do start_replica "$i"; done
for i in 0 1 2; do wait_healthy "${ports[$i]}" || fail_now "replica $((i + 1)) did not start"; done

# docker/nginx.conf with only its "deploy:" lines pointed at the loopback ports.
sed -e "s|server quadpatch-1:8080 |server 127.0.0.1:${ports[0]} |" \
  -e "s|server quadpatch-2:8080 |server 127.0.0.1:${ports[1]} |" \
  -e "s|server quadpatch-3:8080 |server 127.0.0.1:${ports[2]} |" \
  -e "s|listen 8080;  # deploy: listen|listen 127.0.0.1:$lb_port;|" \
  -e "s|access_log /dev/stdout upstream;|access_log $tmp/access.log upstream;|" \
  docker/nginx.conf >"$tmp/nginx.conf"
check "config rewritten on every deploy line" test "$(grep -c '# deploy:' "$tmp/nginx.conf")" -eq 3
nginx -t -p "$tmp" -c "$tmp/nginx.conf" -g "pid $tmp/nginx.pid; error_log $tmp/nginx.log;" \
  >"$tmp/nginx-t.log" 2>&1 || { cat "$tmp/nginx-t.log"; fail_now "nginx rejects the config"; }
nginx -p "$tmp" -c "$tmp/nginx.conf" -g "daemon off; pid $tmp/nginx.pid; error_log $tmp/nginx.log;" \
  >"$tmp/nginx.out" 2>&1 &
nginx_pid=$!
wait_healthy "$lb_port" || fail_now "nginx did not start"

# Every replica answers through nginx before the run.
for _ in $(seq 6); do curl -sf "http://127.0.0.1:$lb_port/healthz" -o /dev/null; done
for i in 0 1 2; do
  check "replica $((i + 1)) gets traffic through nginx" \
    grep -q " up=127.0.0.1:${ports[$i]} " "$tmp/access.log"
done

WRK_MIX=valid wrk -t2 -c"$connections" -d"${seconds}s" --timeout 10s -s tests/load/mix.lua \
  "http://127.0.0.1:$lb_port" >"$tmp/wrk.out" 2>&1 &
wrk_pid=$!
sleep $((seconds / 4))
kill_ms=$(date +%s%3N)
kill -KILL "${pids[1]}"
wait "${pids[1]}" 2>/dev/null
echo "replica 2 killed with SIGKILL"
sleep $((seconds / 4))
restart_ms=$(date +%s%3N)
lines_before=$(wc -l <"$tmp/replica2.log")
start_replica 1
wait_healthy "${ports[1]}" || fail_now "replica 2 did not restart"
echo "replica 2 restarted after $(((restart_ms - kill_ms) / 1000)) s"
wait "$wrk_pid"
wrk_rc=$?
out="$tmp/wrk.out"
cat "$out"

# Requests that reached nginx while replica 2 was down, and those nginx had to retry.
in_window=$(awk -v a="$kill_ms" -v b="$restart_ms" '{ t = $1 * 1000; if (t >= a && t <= b) n++ } END { print n + 0 }' "$tmp/access.log")
retried=$(grep -c 'up=[^ ]*, ' "$tmp/access.log")
# 499 is wrk closing its connections at the end of the run with requests in flight; a client
# that gave up earlier would show as a wrk timeout above.
non_200=$(awk '$2 != 200 && $2 != 499' "$tmp/access.log" | wc -l)
# Requests replica 2 served after its restart: its access-log lines for /v1 routes.
served_after=$(tail -n +"$((lines_before + 1))" "$tmp/replica2.log" | grep -c ' /v1/')

check "wrk ran" test "$wrk_rc" -eq 0
check "requests went through" test "$(value requests "$out")" -gt 100
check "every answer was 200" test "$(value status_2xx "$out")" -eq "$(value requests "$out")"
for e in connect write timeout; do
  check "no $e errors at the client" test "$(value "errors_$e" "$out")" -eq 0
done
# The one failure no proxy can hide: SIGKILL between the replica's two writes of a response
# (cpp-httplib sends the header, then the body). nginx has forwarded the header by then, so it
# cannot retry and closes the client's connection; wrk counts a read error. nginx logs each
# such cut as "... while reading upstream" (not "... response header"), on replica 2. Any read
# error beyond those cuts is a real failure.
all_cuts=$(grep 'while reading upstream' "$tmp/nginx.log")
cuts=$(grep -c "upstream: \"http://127.0.0.1:${ports[1]}/" <<<"$all_cuts")
other_cuts=$(($(grep -c . <<<"$all_cuts") - cuts))
check "no read errors at the client but responses SIGKILL cut mid-body ($cuts)" \
  test "$(value errors_read "$out")" -le "$cuts"
check "no response cut on a replica that kept running" test "$other_cuts" -eq 0
check "SIGKILL cut at most the responses in flight ($connections connections)" \
  test "$cuts" -le "$connections"
check "nginx logged no failed request" test "$non_200" -eq 0
[ "$non_200" -eq 0 ] || awk '$2 != 200 && $2 != 499' "$tmp/access.log" | head -5
check "requests arrived while a replica was down" test "$in_window" -gt 0
check "traffic returned to the restarted replica" test "$served_after" -gt 0
check "replica 1 kept running" kill -0 "${pids[0]}"
check "replica 3 kept running" kill -0 "${pids[2]}"

failed_requests=$(($(value requests "$out") - $(value status_2xx "$out")))
echo "deploy: $(value requests "$out") requests through nginx, $failed_requests failed;" \
  "$in_window while replica 2 was down, $retried retried by nginx," \
  "$served_after served by replica 2 after its restart," \
  "$cuts cut mid-body by the SIGKILL;" \
  "throughput $(value throughput "$out") req/s, p99 $(value p99_ms "$out") ms"
finish

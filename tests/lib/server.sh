# Shared by the shell suites that start servers (source it). Ports are picked at run time so
# that two runs on one machine (or anything else listening) cannot collide.
#   free_port                 prints a loopback TCP port nobody listens on now
#   wait_healthy PORT [PID]   waits up to 10 s for /healthz on PORT (and PID still alive)
#   start_server LOG CMD...   runs CMD --port P on a free port P, retrying on a lost race;
#                             sets server_pid and server_port; returns non-zero on failure
#   start_server_or_fail LOG CMD...   the same, or prints "0 passed, 1 failed" and exits 1
#   server_suite_setup        makes $tmp, and an EXIT trap that stops $server_pid and removes it
# Ports come from below the kernel's ephemeral range, so that an outgoing connection of a run
# just before (curl, wrk, nginx to its upstreams) cannot hold the port picked; a port that any
# socket still uses is skipped, TIME_WAIT included (connect() to it fails, and so does bind()).
port_taken() {
  if command -v ss >/dev/null; then
    [ -n "$(ss -Htan "( sport = :$1 )" 2>/dev/null)" ]
  else
    (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null
  fi
}
free_port() {
  local p low=32768 span
  read -r low _ </proc/sys/net/ipv4/ip_local_port_range 2>/dev/null || true
  span=$((low - 10000))
  [ "$span" -ge 1000 ] || span=22768
  for _ in $(seq 200); do
    p=$((10000 + RANDOM % span))
    port_taken "$p" && continue
    echo "$p"
    return 0
  done
  return 1
}
wait_healthy() {
  for _ in $(seq 100); do
    if [ -n "${2:-}" ] && ! kill -0 "$2" 2>/dev/null; then return 1; fi
    curl -sf "http://127.0.0.1:$1/healthz" -o /dev/null 2>/dev/null && return 0
    sleep 0.1
  done
  return 1
}
start_server() {
  local log=$1
  shift
  local attempt
  for attempt in 1 2 3 4 5; do
    server_port=$(free_port) || return 1
    "$@" --port "$server_port" >>"$log" 2>&1 &
    server_pid=$!
    if wait_healthy "$server_port" "$server_pid"; then return 0; fi
    kill "$server_pid" 2>/dev/null
    wait "$server_pid" 2>/dev/null
    server_pid=
    grep -q 'cannot listen' "$log" || break
  done
  cat "$log"
  return 1
}
start_server_or_fail() {
  start_server "$@" && return 0
  echo "0 passed, 1 failed"
  exit 1
}
server_suite_cleanup() {
  if [ -n "${server_pid:-}" ]; then
    kill "$server_pid" 2>/dev/null || true
    wait "$server_pid" 2>/dev/null || true  # (also safe under set -e)
  fi
  rm -rf "$tmp"
}
server_suite_setup() {
  tmp=$(mktemp -d)
  server_pid=
  trap server_suite_cleanup EXIT
}

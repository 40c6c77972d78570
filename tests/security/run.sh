#!/usr/bin/env bash
# Security hygiene of a started quadpatch-server, from outside: limits on body, headers,
# sides, total and batch; slow clients cut off by the read timeout; no stack traces or paths
# in error bodies; static files only from their folder, whatever the spelling of "..".
# Usage: tests/security/run.sh [BIN_DIR]   (the server gets a free loopback port at run time)
set -uo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
bin="${1:-build/bin}"
source tests/lib/check.sh
source tests/lib/server.sh
server_suite_setup

# A static folder with one page, and a secret beside it that must never be served.
mkdir -p "$tmp/site/web/sub" && echo "<p>editor</p>" >"$tmp/site/web/index.html"
echo "top secret" >"$tmp/site/secret.txt"
echo "sub page" >"$tmp/site/web/sub/page.txt"
ln -s "$tmp/site/secret.txt" "$tmp/site/web/link.txt"

start_server_or_fail "$tmp/server.log" "$bin/quadpatch-server" --host 127.0.0.1 \
  --max-body-bytes 65536 --max-batch 8 --read-timeout 1 --write-timeout 1 \
  --static-dir "$tmp/site/web"
port=$server_port
url="http://127.0.0.1:$port"

# post PATH BODY_FILE: prints "STATUS CODE" (error.code, or - for none).
post() {
  local status
  status=$(curl -s -o "$tmp/body" -w '%{http_code}' -H 'Content-Type: application/json' \
    --data-binary @"$2" "$url$1")
  echo "$status $(jq -r '.error.code // "-"' "$tmp/body" 2>/dev/null || echo not-json)"
}
expect_post() {  # expect_post NAME PATH BODY "STATUS CODE"
  printf '%s' "$3" >"$tmp/req"
  local got
  got=$(post "$2" "$tmp/req")
  check "$1 (got $got)" test "$got" = "$4"
}

# Body size: over --max-body-bytes is refused before parsing.
head -c 70000 /dev/zero | tr '\0' ' ' >"$tmp/big"
check "body over the limit is 413 payload_too_large" test "$(post /v1/quadrangulate "$tmp/big")" = "413 payload_too_large"
# API caps.
expect_post "seventeen sides (over the cap of 16)" /v1/quadrangulate '{"sides":[1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,2]}' "422 unsupported_sides"
expect_post "total over the cap" /v1/quadrangulate '{"sides":[1500,1502]}' "413 too_large"
expect_post "one huge side" /v1/quadrangulate '{"sides":[99999999999,1]}' "413 too_large"
batch='{"requests":['$(printf '{"sides":[2,2]},%.0s' $(seq 9))'{"sides":[2,2]}]}'
expect_post "batch over --max-batch" /v1/batch "$batch" "413 too_large"
deep=$(printf '[%.0s' $(seq 5000))
expect_post "deep nesting" /v1/quadrangulate "$deep" "400 malformed_json"

# Headers: one header over cpp-httplib's 8 KB line limit, and a very long URI.
long=$(head -c 20000 /dev/zero | tr '\0' a)
status=$(curl -s -o "$tmp/body" -w '%{http_code}' -H "X-Long: $long" "$url/healthz")
check "oversized header is refused with 4xx (got $status)" test "$status" -ge 400 -a "$status" -lt 500
status=$(curl -s -o "$tmp/body" -w '%{http_code}' "$url/v1/patterns?x=$long")
check "oversized URI is refused with 4xx (got $status)" test "$status" -ge 400 -a "$status" -lt 500
check "server alive after oversized headers" curl -sf "$url/healthz" -o /dev/null

# Slow clients are cut off by the read timeout (1 s here).
# disconnected_soon REQUEST: sends REQUEST and stalls; true when the server closes within 6 s.
disconnected_soon() {
  local start rc
  start=$(date +%s)
  exec 3<>"/dev/tcp/127.0.0.1/$port"
  printf '%b' "$1" >&3
  timeout 8 cat <&3 >"$tmp/slow" 2>/dev/null
  rc=$?
  exec 3>&-
  test "$rc" -eq 0 -a $(($(date +%s) - start)) -le 6
}
check "slow header sender is disconnected by the read timeout" \
  disconnected_soon 'POST /v1/quadrangulate HTTP/1.1\r\nHost: x\r\nContent-Length: 100\r\n'
check "slow body sender is disconnected by the read timeout" \
  disconnected_soon 'POST /v1/quadrangulate HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 100\r\n\r\n{"si'
check "server alive after slow clients" curl -sf "$url/healthz" -o /dev/null

# Error bodies carry no stack traces, source paths or exception text.
leaky=0
for req in '{"sides":[3,5,' '{"sides":[3,5,2,3]}' '[]' '{"sides":"x"}' '{"requests":1}' "$(printf '\xff\xfe')"; do
  for route in /v1/quadrangulate /v1/adjust /v1/transfer /v1/batch /v1/alternatives; do
    printf '%s' "$req" >"$tmp/req"
    curl -s -H 'Content-Type: application/json' --data-binary @"$tmp/req" "$url$route" >"$tmp/body"
    if grep -qE "$root|\.cpp|\.h:|what\(\)|std::|0x[0-9a-f]{6,}|/usr/" "$tmp/body"; then
      leaky=$((leaky + 1))
      echo "leaky body from $route: $(head -c 200 "$tmp/body")"
    fi
  done
done
check "no internals in error bodies" test "$leaky" -eq 0

# Static files: served from their folder, never from outside it.
check "index served" test "$(curl -s "$url/")" = "<p>editor</p>"
check "sub file served" test "$(curl -s "$url/sub/page.txt")" = "sub page"
escapes=0
for path in /../secret.txt /%2e%2e/secret.txt /%2E%2E/secret.txt /..%2fsecret.txt /%2e%2e%2fsecret.txt \
  /sub/../../secret.txt /sub/%2e%2e/%2e%2e/secret.txt /%252e%252e/secret.txt /..%5csecret.txt \
  /%2e%2e%5csecret.txt /.%2e/secret.txt /link.txt "/%00../secret.txt" "/sub/..%00/../secret.txt"; do
  status=$(curl -s --path-as-is -o "$tmp/body" -w '%{http_code}' "$url$path")
  if grep -q "top secret" "$tmp/body" || [ "$status" -lt 400 ] || [ "$status" -ge 500 ]; then
    escapes=$((escapes + 1))
    echo "escape or bad status $status for $path"
  fi
done
check "no path traversal with encoded .. (14 spellings)" test "$escapes" -eq 0
check "server still running" kill -0 "$server_pid"

finish

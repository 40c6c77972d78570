#!/usr/bin/env bash
# The HTTP contract from outside: starts the built quadpatch-server on a free loopback port,
# drives every endpoint and error with curl, checks statuses and bodies with jq, and stops it.
# Every answer (and the request of every 2xx answer) is then validated against the server's
# own /openapi.json with a JSON Schema validator (openapi_check.py, python3-jsonschema): a
# field, status or error code the code answers but the document does not state fails here.
# Usage: tests/integration/run.sh [BIN_DIR]
set -uo pipefail
bin="${1:-build/bin}/quadpatch-server"
tmp=$(mktemp -d)
source "$(dirname "$0")/../lib/check.sh"
server_pid=""
loaders=()
cleanup() {
  if [ ${#loaders[@]} -gt 0 ]; then kill "${loaders[@]}" 2>/dev/null; fi
  if [ -n "$server_pid" ] && kill -0 "$server_pid" 2>/dev/null; then kill -TERM "$server_pid"; fi
  rm -rf "$tmp"
}
trap cleanup EXIT

# start_server LOG ARGS...: starts the server on port 0 and sets $base from its log line.
start_server() {
  local log=$1
  shift
  "$bin" --host 127.0.0.1 --port 0 "$@" >"$log" 2>&1 &
  server_pid=$!
  local port=""
  for _ in $(seq 1 100); do
    port=$(sed -n 's|.*listening on http://127.0.0.1:\([0-9]*\).*|\1|p' "$log" | head -1)
    [ -n "$port" ] && break
    sleep 0.05
  done
  if [ -z "$port" ]; then
    echo "server did not start:"
    cat "$log"
    exit 1
  fi
  base="http://127.0.0.1:$port"
  port_number=$port
}

stop_server() {
  kill -TERM "$server_pid"
  wait "$server_pid"
  local rc=$?
  server_pid=""
  return $rc
}

# Every exchange made through req (and record) is kept for openapi_check.py.
answers="$tmp/answers"
mkdir -p "$answers"
recorded=0
# record METHOD PATH [REQUEST_FILE]: keeps the last answer ($status, $tmp/headers, $tmp/body).
record() {
  recorded=$((recorded + 1))
  local r="$answers/$recorded"
  echo "$1 $2 $status" >"$r.meta"
  cp "$tmp/headers" "$r.headers"
  cp "$tmp/body" "$r.body"
  if [ -n "${3-}" ]; then cp "$3" "$r.request"; fi
}

# req METHOD PATH [BODY [CONTENT_TYPE [HEADER]]]: sets $status, $body ($tmp/body) and $seconds.
req() {
  local method=$1 path=$2 data=${3-} type=${4-application/json} extra=${5-}
  local args=(-s --path-as-is -o "$tmp/body" -D "$tmp/headers" -w '%{http_code} %{time_total}' -X "$method")
  local sent=""
  if [ $# -ge 3 ]; then
    printf '%s' "$data" >"$tmp/request"
    args+=(-H "Content-Type: $type" --data-binary @"$tmp/request")
    sent="$tmp/request"
  fi
  if [ -n "$extra" ]; then args+=(-H "$extra"); fi
  local out
  out=$(curl "${args[@]}" --max-time 20 "$base$path")
  status=${out%% *}
  seconds=${out##* }
  body=$(cat "$tmp/body")
  record "$method" "$path" "$sent"
}
code() { jq -r '.error.code // empty' "$tmp/body" 2>/dev/null; }
header() { grep -i "^$1:" "$tmp/headers" | head -1 | cut -d' ' -f2- | tr -d '\r'; }
quick() { awk -v s="$seconds" 'BEGIN { exit !(s < 2) }'; }
# expect_error NAME METHOD PATH BODY STATUS CODE [CONTENT_TYPE]
expect_error() {
  local name=$1 method=$2 path=$3 data=$4 want_status=$5 want_code=$6 type=${7-application/json}
  req "$method" "$path" "$data" "$type"
  check "$name: status $want_status" test "$status" = "$want_status"
  check "$name: code $want_code" test "$(code)" = "$want_code"
  check "$name: message" test -n "$(jq -r '.error.message // empty' "$tmp/body")"
  check "$name: quick" quick
}

web="$tmp/web"
mkdir -p "$web/css"
echo '<!doctype html><title>quadpatch editor</title>' >"$web/index.html"
echo 'export const answer = 42;' >"$web/app.js"
echo 'body { margin: 0 }' >"$web/css/style.css"
echo 'TOP-SECRET' >"$tmp/secret.txt"

start_server "$tmp/server.log" --read-timeout 0.5 --max-body-bytes 65536 \
  --max-network-body-bytes 150000 --static-dir "$web" \
  --cors-origins http://editor.example --threads 4

choice='{"id":1,"permutation":3,"variables":{"p0":1,"p1":2,"p2":2,"p3":3,"x":3}}'
head -c 100000 /dev/zero | tr '\0' ' ' >"$tmp/big.json"
echo '{"sides":[8,6,4,10]}' >"$tmp/part.json"

# --- endpoints ---
req GET /healthz
check "healthz 200" test "$status" = 200
check "healthz status" test "$(jq -r .status "$tmp/body")" = ok
check "healthz limits" test "$(jq .limits.max_body_bytes "$tmp/body")" = 65536
check "request id header" test -n "$(header X-Request-Id)"

req GET /v1/limits
check "limits 200" test "$status" = 200
check "limits state the flags and defaults" test "$(jq \
  '. == {"max_sides":16,"max_total":2000,"max_batch":256,"max_patches":20000,"max_quads":2000000,"batch_budget":4,"max_body_bytes":65536,"max_network_body_bytes":150000,"deadline_seconds":10}' \
  "$tmp/body")" = true
healthz_limits=$(curl -s "$base/healthz" | jq -c .limits)
check "healthz carries the same limits" test "$healthz_limits" = "$(jq -c . "$tmp/body")"

req POST /v1/quadrangulate '{"sides":[8,6,4,10]}'
check "quadrangulate 200" test "$status" = 200
check "quadrangulate json type" test "$(header Content-Type)" = "application/json; charset=utf-8"
check "sides echoed" test "$(jq -c .sides "$tmp/body")" = '[8,6,4,10]'
check "every face a quad" test "$(jq -c '[.mesh.faces[] | length] | unique' "$tmp/body")" = '[4]'
check "side lengths as requested" test "$(jq -c '[.mesh.sides[] | length - 1]' "$tmp/body")" = '[8,6,4,10]'
check "singularities match the pattern" test \
  "$(jq '.singularities | length' "$tmp/body")" = "$(jq .pattern.irregular_vertices "$tmp/body")"
vertices=$(jq '.mesh.vertices | length' "$tmp/body")
faces=$(jq '.mesh.faces | length' "$tmp/body")

req POST '/v1/quadrangulate?format=obj' '{"sides":[8,6,4,10]}'
check "obj 200" test "$status" = 200
check "obj text/plain" test "${body:0:1}" = "#" -a "$(header Content-Type | cut -d';' -f1)" = text/plain
check "obj vertex count" test "$(grep -c '^v ' "$tmp/body")" = "$vertices"
check "obj face count" test "$(grep -c '^f ' "$tmp/body")" = "$faces"

req POST '/v1/quadrangulate?format=svg' '{"sides":[8,6,4,10]}'
check "svg 200" test "$status" = 200
check "svg type" test "$(header Content-Type)" = "image/svg+xml; charset=utf-8"
check "svg picture" grep -q '<svg' "$tmp/body"
check "svg marks valence 3 and 5" test "$(grep -o 'data-valence="[35]"' "$tmp/body" | sort -u | wc -l)" = 2

req POST /v1/quadrangulate '{"sides":[8,6,4,10],"alternatives":true,"controls":true}'
check "alternatives and controls added" test "$(jq '(.alternatives | length) > 0 and (.controls.variables | length) == 5' "$tmp/body")" = true

req POST /v1/quadrangulate '{"sides":[3,5,2,3],"odd":"triangle"}'
check "odd triangle fill 200" test "$status" = 200
check "odd fill names its triangle" test "$(jq '.triangles | length' "$tmp/body")" = 1
req POST /v1/quadrangulate '{"sides":[2,2,2,1],"odd":"triangle","boundary":{"points":[[0,0,0],[1,0,0],[2,0,0],[2,1,0],[2,2,1],[1,2,0],[0,2,0]],"ring":[[-1,-1,1],[1,-1,1],[3,-1,1],[3,1,1],[3,3,1],[1,3,1],[-1,3,1]]}}'
check "boundary points with a ring 200" test "$status" = 200
req POST /v1/quadrangulate '{"sides":[2,2,2,2],"boundary":{"corners":[[0,0],[2,0],[2,2],[0,2]]},"controls":true}'
check "boundary corners 200" test "$status" = 200
req POST /v1/quadrangulate '{"sides":[1,1,1,3],"prefer":"fewest_singularities"}'
check "a forced singularity on a side is said" test "$(jq -c .side_singularities "$tmp/body")" = '{"count":1,"forced":true}'
# A loop without sides: the server chooses the corners (four of the octagon's eight).
octagon='[[1.0,0.0],[0.853553,0.353553],[0.707107,0.707107],[0.353553,0.853553],[0.0,1.0],[-0.353553,0.853553],[-0.707107,0.707107],[-0.853553,0.353553],[-1.0,0.0],[-0.853553,-0.353553],[-0.707107,-0.707107],[-0.353553,-0.853553],[-0.0,-1.0],[0.353553,-0.853553],[0.707107,-0.707107],[0.853553,-0.353553]]'
req POST /v1/quadrangulate '{"boundary":{"loop":'"$octagon"'},"alternatives":true}'
check "loop 200" test "$status" = 200
check "loop gets four corners" test "$(jq -c '[(.loop.corners | length), .sides]' "$tmp/body")" = '[4,[4,4,4,4]]'
check "loop alternatives listed" test "$(jq '.loop.alternatives | length > 0' "$tmp/body")" = true
req POST /v1/quadrangulate '{"boundary":{"loop":'"$octagon"'},"corners":[0,2,4,6,8,10,12,14]}'
check "loop with pinned corners 200" test "$status" = 200
check "pinned corners kept" test "$(jq -c .loop.corners "$tmp/body")" = '[0,2,4,6,8,10,12,14]'
req POST /v1/quadrangulate '{"boundary":{"loop":'"$octagon"'},"num_sides":[3]}'
check "loop num_sides 200" test "$(jq '.loop.corners | length' "$tmp/body")" = 3
req POST /v1/quadrangulate '{"boundary":{"loop":'"$octagon"'},"sides":[16]}'
check "loop with sides 400" test "$status" = 400 -a "$(jq -r .error.field "$tmp/body")" = sides
req POST '/v1/quadrangulate?format=svg' '{"boundary":{"loop":'"$octagon"'}}'
check "loop svg 200" test "$status" = 200
req POST /v1/quadrangulate '{"sides":[3,5,2,4,6,3,1],"alternatives":true,"controls":true}'
check "decomposition with alternatives 200" test "$status" = 200
check "decomposition has parts and chords" test "$(jq '(.decomposition | length) > 1 and (.chords | length) > 0' "$tmp/body")" = true

req POST /v1/alternatives '{"sides":[3,5,2,4]}'
check "alternatives 200" test "$status" = 200
check "alternatives listed" test "$(jq '.alternatives | length > 0' "$tmp/body")" = true

req POST /v1/adjust "{\"sides\":[8,6,4,10],\"pattern\":$choice,\"variable\":\"p0\",\"direction\":\"increase\"}"
check "adjust 200" test "$status" = 200
check "adjust raised p0" test "$(jq .pattern.variables.p0 "$tmp/body")" = 2

req POST /v1/transfer "{\"sides\":[8,6,4,10],\"pattern\":$choice,\"from\":\"p0\",\"to\":\"p2\"}"
check "transfer 200" test "$status" = 200
check "transfer moved a unit" test "$(jq -c '[.pattern.variables.p0, .pattern.variables.p2]' "$tmp/body")" = '[0,3]'

req POST /v1/batch '{"requests":[{"sides":[8,6,4,10]},{"sides":[3,5,2,3]},{"sides":[3,5,2,4]}]}'
check "batch 200" test "$status" = 200
check "batch keeps order" test "$(jq -c '[.results[] | .sides // .error.code]' "$tmp/body")" = '[[8,6,4,10],"odd_total",[3,5,2,4]]'

# A network: two quads and a triangle fan around a shared vertex, one curve bent.
network='{"vertices":[[0,0,0],[1,0,0],[2,0,0],[2,1,0],[1,1,0],[0,1,0],[1,2,0]],
  "patches":[[0,1,4,5],[1,2,3,4],[5,4,6],[4,3,6]],
  "curves":[{"ends":[1,4],"points":[[1.2,0.5,0]]}],"edge_length":0.2}'
req POST /v1/network "$network"
check "network 200" test "$status" = 200
check "network counts per curve" test "$(jq '.counts | length' "$tmp/body")" = 10
check "network default regularity" test "$(jq .regularity.weight "$tmp/body")" = 0.5
check "network optimal iff no gap" test "$(jq '.optimal == (.regularity.gap == 0)' "$tmp/body")" = true
check "network quads only" test "$(jq -c '[.mesh.faces[] | length] | unique' "$tmp/body")" = '[4]'
check "network patch totals even" test "$(jq '[.patches[] | (.sides | add) % 2] | unique' -c "$tmp/body")" = '[0]'
check "network vertices kept" test "$(jq -c '.mesh.vertices[6]' "$tmp/body")" = '[1,2,0]'
check "network faces partitioned" test "$(jq '([.patches[].faces[1]] | add) == (.mesh.faces | length)' "$tmp/body")" = true
check "network no fold" test "$(jq .quality.inverted_quads "$tmp/body")" = 0
# Each directed edge at most once (one orientation) and each edge in at most two faces.
check "network one orientation" test "$(jq '[.mesh.faces[] | . as $f | range(4) | [$f[.], $f[(. + 1) % 4]]] | (length == (unique | length))' "$tmp/body")" = true
network_faces=$(jq '.mesh.faces | length' "$tmp/body")
prev=$(jq -c '.counts' "$tmp/body")
req POST '/v1/network?format=obj' "$network"
check "network obj 200" test "$status" = 200
check "network obj faces" test "$(grep -c '^f ' "$tmp/body")" = "$network_faces"
fix=$(echo "$network" | jq -c --argjson p "$prev" '. + {previous: $p, fixed: [{ends: [0, 1], count: ($p[0].count + 2)}], fill: false}')
req POST /v1/network "$fix"
check "network fix + previous moves only the fixed curve" test "$(jq .changed "$tmp/body")" = 1
check "network counts only" test "$(jq 'has("mesh")' "$tmp/body")" = false
req POST /v1/network "$(echo "$network" | jq -c '. + {regularity: 0}')"
check "network regularity 0 200" test "$status" = 200
check "network regularity 0 optimal" test "$(jq .optimal "$tmp/body")" = true
check "network regularity 0 no block" test "$(jq 'has("regularity")' "$tmp/body")" = false
expect_error "network bad index" POST /v1/network '{"vertices":[[0,0],[1,0],[1,1]],"patches":[[0,1,5]],"edge_length":0.5}' 400 invalid_field
check "network bad index names it" test "$(jq -r .error.field "$tmp/body")" = 'patches[0][2]'
expect_error "network third patch" POST /v1/network '{"vertices":[[0,0],[1,0],[1,1],[0,1],[2,2]],"patches":[[0,1,2],[1,0,3],[0,1,4]],"edge_length":0.5}' 400 invalid_field
expect_error "network 17 sides" POST /v1/network "$(jq -cn '{vertices: [range(17) | [., 0]], patches: [[range(17)]], edge_length: 0.5}')" 422 unsupported_sides
expect_error "network infeasible fix" POST /v1/network '{"vertices":[[0,0],[1,0],[1,1],[0,1]],"patches":[[0,1,2,3]],"edge_length":0.5,"fixed":[{"ends":[0,1],"count":1},{"ends":[1,2],"count":1},{"ends":[2,3],"count":1},{"ends":[3,0],"count":2}]}' 422 counts_infeasible
expect_error "network too many quads" POST /v1/network '{"vertices":[[0,0],[1,0],[1,1],[0,1]],"patches":[[0,1,2,3]],"edge_length":0.0001}' 413 too_large
expect_error "network svg" POST '/v1/network?format=svg' "$network" 400 invalid_field

req GET /v1/patterns
check "patterns 200" test "$status" = 200
check "patterns fields" test "$(jq '[.patterns[] | has("sides") and has("id") and has("variables") and has("columns") and has("constant") and has("irregular_vertices")] | all' "$tmp/body")" = true
check "twenty patterns" test "$(jq '.patterns | length' "$tmp/body")" -ge 20

# --- the OpenAPI document: every route in it answers ---
req GET /openapi.json
check "openapi 3" test "$(jq -r '.openapi | startswith("3.")' "$tmp/body")" = true
cp "$tmp/body" "$tmp/openapi.json"
while read -r method path; do
  case "$path" in
    /v1/adjust) data="{\"sides\":[8,6,4,10],\"pattern\":$choice,\"variable\":\"p1\",\"direction\":\"decrease\"}" ;;
    /v1/transfer) data="{\"sides\":[8,6,4,10],\"pattern\":$choice,\"from\":\"p1\",\"to\":\"p3\"}" ;;
    /v1/batch) data='{"requests":[{"sides":[2,2]}]}' ;;
    /v1/network) data='{"vertices":[[0,0],[1,0],[1,1],[0,1]],"patches":[[0,1,2,3]],"edge_length":0.5}' ;;
    *) data='{"sides":[3,5,2,4]}' ;;
  esac
  if [ "$method" = get ]; then req GET "$path"; else req POST "$path" "$data"; fi
  check "openapi route $method $path answers 200" test "$status" = 200
done < <(jq -r '.paths | to_entries[] | .key as $p | .value | keys[] | "\(.) \($p)"' "$tmp/openapi.json")

# --- every error code ---
expect_error "malformed json" POST /v1/quadrangulate '{"sides":[8,6' 400 malformed_json
expect_error "empty body" POST /v1/quadrangulate '' 400 malformed_json
expect_error "deep nesting" POST /v1/quadrangulate "$(printf '%0.s[' $(seq 1 20000))" 400 malformed_json
expect_error "huge number" POST /v1/quadrangulate '{"sides":[1e400,2]}' 400 malformed_json
expect_error "huge integer" POST /v1/quadrangulate '{"sides":[123456789012345678901234567890,2]}' 400 invalid_field
expect_error "wrong type" POST /v1/quadrangulate '{"sides":"8 6 4 10"}' 400 invalid_field
expect_error "wrong type in list" POST /v1/quadrangulate '{"sides":[8,"6",4,10]}' 400 invalid_field
expect_error "unknown field" POST /v1/quadrangulate '{"sides":[2,2],"colour":"red"}' 400 invalid_field
expect_error "bad format" POST '/v1/quadrangulate?format=stl' '{"sides":[2,2]}' 400 invalid_field
expect_error "odd total" POST /v1/quadrangulate '{"sides":[3,5,2,3]}' 422 odd_total
expect_error "one side" POST /v1/quadrangulate '{"sides":[4]}' 422 unsupported_sides
expect_error "side too small" POST /v1/quadrangulate '{"sides":[2,0,2]}' 422 side_too_small
expect_error "too few edges" POST /v1/quadrangulate '{"sides":[1,1]}' 422 too_few_edges
expect_error "too large" POST /v1/quadrangulate '{"sides":[1500,1500]}' 413 too_large
expect_error "infeasible choice" POST /v1/quadrangulate \
  '{"sides":[8,6,4,10],"pattern":{"id":1,"permutation":3,"variables":{"p0":1,"p1":2,"p2":2,"p3":3,"x":4}}}' 422 infeasible_choice
expect_error "unknown variable" POST /v1/adjust "{\"sides\":[8,6,4,10],\"pattern\":$choice,\"variable\":\"q\",\"direction\":\"increase\"}" 422 unknown_variable
expect_error "adjustment infeasible" POST /v1/adjust "{\"sides\":[8,6,4,10],\"pattern\":$choice,\"variable\":\"x\",\"direction\":\"increase\"}" 422 adjustment_infeasible
expect_error "transfer infeasible" POST /v1/transfer "{\"sides\":[8,6,4,10],\"pattern\":$choice,\"from\":\"p0\",\"to\":\"x\"}" 422 transfer_infeasible
expect_error "not found" GET /v2/nothing '' 404 not_found
expect_error "method not allowed" GET /v1/quadrangulate '' 405 method_not_allowed
check "405 lists Allow" test "$(header Allow)" = "POST, OPTIONS"
expect_error "unsupported media type" POST /v1/quadrangulate '{"sides":[2,2]}' 415 unsupported_media_type text/plain
expect_error "form post" POST /v1/quadrangulate 'sides=2,2' 415 unsupported_media_type application/x-www-form-urlencoded
# cpp-httplib parses multipart bodies by itself; the routes still answer 415, on every POST route.
for route in /v1/quadrangulate /v1/alternatives /v1/adjust /v1/transfer /v1/batch /v1/network; do
  expect_error "multipart JSON on $route" POST "$route" '{"sides":[8,6,4,10]}' 415 unsupported_media_type \
    'multipart/form-data; boundary=x'
  out=$(curl -s -o "$tmp/body" -D "$tmp/headers" -w '%{http_code}' -F 'sides=[8,6,4,10]' -F "file=@$tmp/part.json" \
    --max-time 10 "$base$route" 2>/dev/null || true)
  status=$out
  record POST "$route"
  check "multipart upload on $route: 415 (got $status)" test "$status" = 415 -a "$(code)" = unsupported_media_type
done
out=$(curl -s -o "$tmp/body" -D "$tmp/headers" -w '%{http_code} %{time_total}' -H 'Content-Type: application/json' \
  --data-binary @"$tmp/big.json" --max-time 10 "$base/v1/quadrangulate")
status=${out%% *}
seconds=${out##* }
record POST /v1/quadrangulate
check "oversized body 413" test "$status" = 413
check "oversized body code" test "$(code)" = payload_too_large
check "oversized body quick" quick
# /v1/network has a limit of its own: the same body is read (and refused as JSON), one above
# the network limit is refused unread.
for size in 100000 200000; do
  head -c $size /dev/zero | tr '\0' ' ' >"$tmp/net.json"
  out=$(curl -s -o "$tmp/body" -D "$tmp/headers" -w '%{http_code}' -H 'Content-Type: application/json' \
    --data-binary @"$tmp/net.json" --max-time 10 "$base/v1/network")
  status=$out
  record POST /v1/network
  if [ $size = 100000 ]; then
    check "network body under its own limit is read" test "$status" = 400 -a "$(code)" = malformed_json
  else
    check "network body over its own limit 413" test "$status" = 413 -a "$(code)" = payload_too_large
  fi
done
batch=$(jq -cn '{requests: [range(300) | {sides: [2, 2]}]}')
expect_error "batch too large" POST /v1/batch "$batch" 413 too_large
heavy=$(jq -cn '{requests: [range(5) | {sides: [1000, 1000]}]}')
expect_error "batch over budget" POST /v1/batch "$heavy" 413 too_large

# A client that sends half a body and stalls is answered after the read timeout (0.5 s).
start=$EPOCHREALTIME
exec 3<>"/dev/tcp/127.0.0.1/$port_number"
printf 'POST /v1/quadrangulate HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 50\r\n\r\n{"sides":' >&3
status_line=""
IFS= read -r -t 3 status_line <&3
elapsed=$(awk -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { print b - a }')
reply=$(timeout 1 cat <&3)
exec 3<&-
check "slow client gets 400" grep -q '^HTTP/1.1 400' <<<"$status_line"
check "slow client gets malformed_json" grep -q '"malformed_json"' <<<"$reply"
check "slow client answered quickly" awk -v s="$elapsed" 'BEGIN { exit !(s < 2) }'
# Headers that never end: answered 400 (or dropped) after the read timeout, never 200.
start=$EPOCHREALTIME
exec 3<>"/dev/tcp/127.0.0.1/$port_number"
printf 'GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: ' >&3
status_line=""
IFS= read -r -t 3 status_line <&3
elapsed=$(awk -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { print b - a }')
exec 3<&-
check "slow headers cut off quickly" awk -v s="$elapsed" 'BEGIN { exit !(s < 2) }'
check "slow headers get 400 or nothing" test -z "$status_line" -o "${status_line:0:12}" = "HTTP/1.1 400"

# --- static files and traversal ---
req GET /
check "index served" test "$status" = 200 -a "$(header Content-Type)" = "text/html; charset=utf-8"
check "index content" grep -q 'quadpatch editor' "$tmp/body"
req GET /app.js
check "js type" test "$(header Content-Type)" = "text/javascript; charset=utf-8"
req GET /css/style.css
check "css type" test "$(header Content-Type)" = "text/css; charset=utf-8"
for path in /../secret.txt /%2e%2e/secret.txt /css/%2E%2E/%2e%2e/secret.txt /..%2fsecret.txt \
  /%2e%2e%2fsecret.txt /..%5csecret.txt /%252e%252e/secret.txt; do
  req GET "$path"
  check "traversal $path refused" test "$status" = 404 -o "$status" = 400
  check "traversal $path leaks nothing" test "$(grep -c TOP-SECRET "$tmp/body")" = 0
done

# --- CORS ---
curl -s -o /dev/null -D "$tmp/headers" -X OPTIONS -H 'Origin: http://editor.example' \
  -H 'Access-Control-Request-Method: POST' "$base/v1/quadrangulate"
check "preflight allows the origin" test "$(header Access-Control-Allow-Origin)" = http://editor.example
check "preflight allows POST" grep -qi '^Access-Control-Allow-Methods:.*POST' "$tmp/headers"
curl -s -o /dev/null -D "$tmp/headers" -H 'Origin: http://other.example' "$base/healthz"
check "other origins get no CORS header" test -z "$(header Access-Control-Allow-Origin)"

# --- compression: gzip (fast) for a client that takes it, never Brotli, nothing without ---
big4='{"sides":[100,100,100,100]}'  # 10,000 faces
for fmt in obj json svg; do
  curl -s -o "$tmp/plain.$fmt" -D "$tmp/headers" -H 'Content-Type: application/json' \
    --data-binary "$big4" "$base/v1/quadrangulate?format=$fmt"
  check "$fmt: no Content-Encoding without Accept-Encoding" test -z "$(header Content-Encoding)"
  out=$(curl -s -o "$tmp/packed.$fmt" -D "$tmp/headers" -w '%{http_code} %{time_total}' \
    -H 'Accept-Encoding: br, gzip' -H 'Content-Type: application/json' --data-binary "$big4" \
    "$base/v1/quadrangulate?format=$fmt")
  status=${out%% *}
  seconds=${out##* }
  check "$fmt: 200 with br, gzip" test "$status" = 200
  check "$fmt: gzip-compressed, not Brotli (got '$(header Content-Encoding)')" test "$(header Content-Encoding)" = gzip
  check "$fmt: compressed fast (${seconds}s; Brotli at quality 11 took 1.6 s)" \
    awk -v s="$seconds" 'BEGIN { exit !(s < 0.5) }'
  check "$fmt: decompresses to the plain answer" cmp -s <(gunzip -c "$tmp/packed.$fmt") "$tmp/plain.$fmt"
  check "$fmt: at most a third of the plain size" \
    test "$(stat -c %s "$tmp/packed.$fmt")" -lt "$(($(stat -c %s "$tmp/plain.$fmt") / 3))"
done
check "obj has 10,000 faces" test "$(grep -c '^f ' "$tmp/plain.obj")" = 10000
check "json has 10,000 faces" test "$(jq '.mesh.faces | length' "$tmp/plain.json")" = 10000
req POST /v1/quadrangulate "$big4" application/json 'Accept-Encoding: br'
check "br alone gets no compression" test -z "$(header Content-Encoding)"

# --- deadlines: a tiny deadline_ms on a large patch stops it with 503 and Retry-After ---
req POST '/v1/quadrangulate?format=obj' '{"sides":[300,300,300,300],"deadline_ms":1}'
check "tiny deadline: 503" test "$status" = 503
check "tiny deadline: deadline_exceeded" test "$(code)" = deadline_exceeded
check "tiny deadline: Retry-After" test -n "$(header Retry-After)"
expect_error "deadline_ms must be positive" POST /v1/quadrangulate '{"sides":[8,6,4,10],"deadline_ms":0}' 400 invalid_field
req POST /v1/quadrangulate '{"sides":[8,6,4,10],"deadline_ms":60000}'
check "a long deadline_ms is fine" test "$status" = 200

# --- metrics, and the last-resort handler was never reached ---
req GET /metrics
check "metrics text" test "$(header Content-Type | cut -d';' -f1)" = text/plain
check "metrics count requests" grep -q '^qp_http_requests_total{route="/v1/quadrangulate",method="POST",status="422"} ' "$tmp/body"
check "metrics latency histogram" grep -q '^qp_http_request_duration_seconds_bucket{route="/v1/batch",le="+Inf"} ' "$tmp/body"
check "metrics in flight" grep -q '^qp_http_requests_in_flight 1$' "$tmp/body"
check "no 500 on any input" test "$(grep -c 'status="500' "$tmp/body")" = 0
check "internal handler never ran" grep -q '^qp_http_internal_errors_total 0$' "$tmp/body"

# --- access log and SIGTERM ---
check "access log line with id" grep -Eq 'GET /healthz 200 [0-9.]+ms id=[0-9a-f]+-[0-9]+' "$tmp/server.log"
check "SIGTERM exits 0" stop_server
check "drain logged" grep -q 'draining' "$tmp/server.log"

# SIGINT stops it the same way.
start_server "$tmp/server2.log"
kill -INT "$server_pid"
wait "$server_pid"
check "SIGINT exits 0" test $? -eq 0
server_pid=""

# --- the listening socket ---
start_server "$tmp/server3.log"
# The listen backlog is raised above cpp-httplib's 5 (ss shows it as Send-Q of a listener).
backlog=$(ss -Hltn "sport = :$port_number" | awk '{print $3}' | head -1)
check "listen backlog is at least 128 (got ${backlog:-none})" test "${backlog:-0}" -ge 128
# A second server cannot share the port (no SO_REUSEPORT): it exits 1 and says why.
"$bin" --host 127.0.0.1 --port "$port_number" >"$tmp/second.log" 2>&1
check "second server on a taken port exits 1" test $? -eq 1
check "second server explains" grep -q 'cannot listen' "$tmp/second.log"
check "first server still answers" curl -sf "$base/healthz" -o /dev/null
stop_server

# --- deadlines under load: the one core busy with a large patch ---
start_server "$tmp/server4.log" --max-compute 1
curl -s -o "$tmp/heavy.out" -w '%{http_code}' --max-time 20 -H 'Content-Type: application/json' \
  -d '{"sides":[500,500,500,500]}' "$base/v1/quadrangulate" >"$tmp/heavy.status" &
loaders+=($!)
for _ in $(seq 1 500); do
  curl -s "$base/metrics" | grep -q '^qp_admission_cores_in_use{lane="heavy"} 1$' && break
  sleep 0.01
done
expect_error "no core within deadline_ms" POST /v1/quadrangulate '{"sides":[8,6,4,10],"deadline_ms":100}' 503 deadline_exceeded
check "queued 503 has Retry-After" test "$(header Retry-After)" -ge 1
check "queued 503 answered at its deadline, not after the large patch" awk -v s="$seconds" 'BEGIN { exit !(s < 0.35) }'
expect_error "batch without a core in time" POST /v1/batch '{"requests":[{"sides":[8,6,4,10]}],"deadline_ms":100}' 503 deadline_exceeded
check "the large patch was computing all along" kill -0 "${loaders[0]}"
wait "${loaders[@]}"
loaders=()
check "the large patch itself finished (got $(cat "$tmp/heavy.status"))" test "$(cat "$tmp/heavy.status")" = 200
req GET /metrics
check "deadline metric counts the queue" awk '$1 == "qp_deadline_exceeded_total{stage=\"queue\"}" && $2 >= 2 { ok = 1 } END { exit !ok }' "$tmp/body"
check "queue depth gauge" grep -q '^qp_admission_queue_depth{lane="heavy"} ' "$tmp/body"
check "wait histogram per lane" grep -q '^qp_admission_wait_seconds_bucket{lane="small",le="+Inf"} ' "$tmp/body"
check "rejected for time per lane" grep -q '^qp_admission_rejected_total{lane="small"} ' "$tmp/body"
stop_server

# --- every answer above against the OpenAPI document ---
if python3 -c 'import jsonschema' 2>/dev/null; then
  python3 "$(dirname "$0")/openapi_check.py" "$tmp/openapi.json" "$answers" \
    --ignore-codes internal,no_pattern >"$tmp/openapi_check.out"
  rc=$?
  cat "$tmp/openapi_check.out"
  check "every answer matches the OpenAPI document" test "$rc" -eq 0
  # The check can fail: a document that lost a field the answers carry is caught.
  jq 'del(.components.schemas.Result.properties.quality)' "$tmp/openapi.json" >"$tmp/drifted.json"
  python3 "$(dirname "$0")/openapi_check.py" "$tmp/drifted.json" "$answers" \
    --ignore-codes internal,no_pattern >"$tmp/drifted.out"
  check "a drifted document fails the check" test $? -eq 1
  check "and names the field" grep -q "'quality' was unexpected" "$tmp/drifted.out"
else
  check "python3-jsonschema is installed (scripts/install-deps.sh)" false
fi

# --- configuration errors ---
"$bin" --port 70000 >/dev/null 2>"$tmp/err"
check "bad port exits 2" test $? -eq 2
check "bad port explained" grep -q 'port' "$tmp/err"
check "help lists flags" bash -c "'$bin' --help | grep -q -- --max-body-bytes"
for flag in --deadline --small-cost --small-reserve --heavy-wait --max-compute QP_DEADLINE; do
  check "help lists $flag" bash -c "'$bin' --help | grep -q -- $flag"
done

finish

-- wrk script for bench/fair.sh: one request on every call (QP_METHOD, default GET; QP_BODY,
-- sent as JSON when set; the path is the URL's). done() prints "key value" lines; answers
-- other than 2xx are counted in non_2xx.
wrk.method = os.getenv("QP_METHOD") or "GET"
local body = os.getenv("QP_BODY")
if body and body ~= "" then
  wrk.body = body
  wrk.headers["Content-Type"] = "application/json"
end

local threads = {}
function setup(thread) table.insert(threads, thread) end
function init(args) bad = 0 end
function response(status, headers, body)
  if status < 200 or status >= 300 then bad = bad + 1 end
end
function done(summary, latency, requests)
  local b = 0
  for _, t in ipairs(threads) do b = b + t:get("bad") end
  io.write(string.format("requests %d\nthroughput %.1f\np50_ms %.3f\np99_ms %.3f\nnon_2xx %d\n",
    summary.requests, summary.requests / (summary.duration / 1e6),
    latency:percentile(50) / 1000, latency:percentile(99) / 1000, b))
end

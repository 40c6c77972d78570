-- wrk script for the fairness test (tests/load/fair.sh) and bench/fair.sh: POSTs one body
-- (QP_FAIR_BODY, default the 16-sided patch with sides of 125) to /v1/quadrangulate on every
-- request and classifies the answers: 2xx; 503 deadline_exceeded with a Retry-After header
-- (the documented answer of an overloaded server); any other 5xx; anything else. done()
-- prints "key value" lines with throughput and latency percentiles.
local body = os.getenv("QP_FAIR_BODY") or
  '{"sides":[125,125,125,125,125,125,125,125,125,125,125,125,125,125,125,125]}'
wrk.method = "POST"
wrk.path = "/v1/quadrangulate"
wrk.body = body
wrk.headers["Content-Type"] = "application/json"

local threads = {}
function setup(thread)
  table.insert(threads, thread)
end

function init(args)
  ok, deadline, other5xx, bad_deadline, other = 0, 0, 0, 0, 0
end

function response(status, headers, body)
  if status >= 200 and status < 300 then
    ok = ok + 1
  elseif status == 503 and string.find(body, '"deadline_exceeded"', 1, true) then
    if headers["Retry-After"] then deadline = deadline + 1 else bad_deadline = bad_deadline + 1 end
  elseif status >= 500 then
    other5xx = other5xx + 1
  else
    other = other + 1
  end
end

function done(summary, latency, requests)
  local t = { ok = 0, deadline = 0, other5xx = 0, bad_deadline = 0, other = 0 }
  for _, thread in ipairs(threads) do
    for k, _ in pairs(t) do t[k] = t[k] + thread:get(k) end
  end
  local e = summary.errors
  io.write(string.format("requests %d\n", summary.requests))
  io.write(string.format("seconds %.2f\n", summary.duration / 1e6))
  io.write(string.format("throughput %.2f\n", summary.requests / (summary.duration / 1e6)))
  io.write(string.format("ok_throughput %.2f\n", t.ok / (summary.duration / 1e6)))
  io.write(string.format("p50_ms %.2f\n", latency:percentile(50) / 1000))
  io.write(string.format("p90_ms %.2f\n", latency:percentile(90) / 1000))
  io.write(string.format("p99_ms %.2f\n", latency:percentile(99) / 1000))
  io.write(string.format("max_ms %.2f\n", latency.max / 1000))
  io.write(string.format("status_2xx %d\nstatus_503_deadline %d\nstatus_503_no_retry_after %d\n",
    t.ok, t.deadline, t.bad_deadline))
  io.write(string.format("status_other_5xx %d\nstatus_other %d\n", t.other5xx, t.other))
  io.write(string.format("errors_connect %d\nerrors_read %d\nerrors_write %d\nerrors_timeout %d\n",
    e.connect, e.read, e.write, e.timeout))
end

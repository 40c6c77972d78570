-- wrk script: cycles through a fixed mix of valid and invalid requests and counts statuses
-- per class in every thread; done() prints them with throughput and latency percentiles as
-- "key value" lines that run.sh checks. WRK_MIX=valid sends only the valid ones (deploy test).

local choice = '"sides":[8,6,4,10],"pattern":{"id":1,"permutation":3,' ..
  '"variables":{"p0":1,"p1":2,"p2":2,"p3":3,"x":3}}'
local json = { ["Content-Type"] = "application/json" }

local valid = {
  { "POST", "/v1/quadrangulate", '{"sides":[3,5,2,4]}' },
  { "POST", "/v1/quadrangulate", '{"sides":[12,10,8,6,14]}' },
  { "POST", "/v1/quadrangulate?format=obj", '{"sides":[6,6,6]}' },
  { "POST", "/v1/quadrangulate?format=svg", '{"sides":[4,4,4,4,4,4]}' },
  { "POST", "/v1/alternatives", '{"sides":[8,6,4,10]}' },
  { "POST", "/v1/adjust", "{" .. choice .. ',"variable":"p0","direction":"increase"}' },
  { "POST", "/v1/transfer", "{" .. choice .. ',"from":"p0","to":"p2"}' },
  { "POST", "/v1/batch", '{"requests":[{"sides":[3,5,2,4]},{"sides":[2,2]},{"sides":[5,5,5,5]}]}' },
  { "GET", "/v1/patterns", nil },
  { "GET", "/healthz", nil },
}
local invalid = {
  { "POST", "/v1/quadrangulate", '{"sides":[3,5,2,3]}' },               -- 422 odd_total
  { "POST", "/v1/quadrangulate", '{"sides":[3,5,' },                    -- 400 malformed_json
  { "POST", "/v1/quadrangulate", '{"sides":[100000,100000]}' },         -- 413 too_large
  { "POST", "/v1/quadrangulate", '{"sides":[1,1,1,1,1,1,2]}' },         -- 422 unsupported_sides
  { "POST", "/v1/adjust", "{" .. choice .. ',"variable":"x","direction":"increase"}' },  -- 422
  { "POST", "/v1/batch", '{"requests":7}' },                            -- 400 invalid_field
  { "GET", "/v1/quadrangulate", nil },                                  -- 405
  { "GET", "/no/such/route", nil },                                     -- 404
  { "GET", "/%2e%2e/%2e%2e/etc/passwd", nil },                          -- 404, no traversal
}

local requests = {}
local threads = {}

function setup(thread)
  table.insert(threads, thread)
end

function init(args)
  local mix = os.getenv("WRK_MIX") or "mixed"
  local list = {}
  for _, r in ipairs(valid) do table.insert(list, r) end
  if mix ~= "valid" then
    for _, r in ipairs(invalid) do table.insert(list, r) end
  end
  for i, r in ipairs(list) do
    local headers = r[3] and json or nil
    requests[i] = wrk.format(r[1], r[2], headers, r[3])
  end
  counter = math.random(#requests)  -- threads start at different places of the mix
  s2xx, s4xx, s5xx, sother = 0, 0, 0, 0
end

function request()
  counter = counter % #requests + 1
  return requests[counter]
end

function response(status, headers, body)
  if status >= 200 and status < 300 then
    s2xx = s2xx + 1
  elseif status >= 400 and status < 500 then
    s4xx = s4xx + 1
  elseif status >= 500 then
    s5xx = s5xx + 1
  else
    sother = sother + 1
  end
end

function done(summary, latency, requests_stats)
  local t2, t4, t5, to = 0, 0, 0, 0
  for _, thread in ipairs(threads) do
    t2 = t2 + thread:get("s2xx")
    t4 = t4 + thread:get("s4xx")
    t5 = t5 + thread:get("s5xx")
    to = to + thread:get("sother")
  end
  local e = summary.errors
  io.write(string.format("requests %d\n", summary.requests))
  io.write(string.format("seconds %.2f\n", summary.duration / 1e6))
  io.write(string.format("throughput %.1f\n", summary.requests / (summary.duration / 1e6)))
  io.write(string.format("p50_ms %.2f\n", latency:percentile(50) / 1000))
  io.write(string.format("p99_ms %.2f\n", latency:percentile(99) / 1000))
  io.write(string.format("max_ms %.2f\n", latency.max / 1000))
  io.write(string.format("status_2xx %d\nstatus_4xx %d\nstatus_5xx %d\nstatus_other %d\n", t2, t4, t5, to))
  io.write(string.format("errors_connect %d\nerrors_read %d\nerrors_write %d\nerrors_timeout %d\n",
    e.connect, e.read, e.write, e.timeout))
end

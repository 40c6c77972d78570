-- wrk script for bench/load.sh: POST one quadrangulate body on every request.
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
wrk.body = os.getenv("QP_BODY") or '{"sides":[8,6,4,10]}'

-- Non-2xx answers would make the figures meaningless: count and report them.
local bad = 0
response = function(status, headers, body)
  if status ~= 200 then bad = bad + 1 end
end
done = function(summary, latency, requests)
  io.write(string.format("non_200 %d\n", summary.errors.status))
end

-- wrk script: POST /api/v1/ik with a reachable pose; prints req/s and latency percentiles.
wrk.method = "POST"
wrk.path = "/api/v1/ik"
wrk.headers["Content-Type"] = "application/json"
wrk.body = '{"pose":{"position":{"x":0.6,"y":0.1,"z":0.4},' ..
           '"orientation":{"x":0,"y":0.7071068,"z":0,"w":0.7071068}},' ..
           '"seed":{"position":[0,1.2,1.5,0,0.4,0]}}'

local non200 = 0
response = function(status, headers, body)
  if status ~= 200 then non200 = non200 + 1 end
end

done = function(summary, latency, requests)
  local seconds = summary.duration / 1e6
  io.write(string.format("rest_ik requests=%d seconds=%.2f req_per_s=%.0f non200=%d " ..
    "errors connect=%d read=%d write=%d timeout=%d\n",
    summary.requests, seconds, summary.requests / seconds, non200,
    summary.errors.connect, summary.errors.read, summary.errors.write, summary.errors.timeout))
  io.write(string.format("rest_ik latency_ms p50=%.3f p90=%.3f p99=%.3f p99.9=%.3f max=%.3f\n",
    latency:percentile(50) / 1e3, latency:percentile(90) / 1e3, latency:percentile(99) / 1e3,
    latency:percentile(99.9) / 1e3, latency.max / 1e3))
end

#!/usr/bin/env bash
# Load benchmark of ik6r-server on loopback: REST POST /api/v1/ik with wrk (req/s, latency
# percentiles), the WebSocket target -> ik round trip, and resident memory before/after.
# usage: bench/backend/run_load.sh [BUILD_DIR]   (env: DURATION=30s CONNECTIONS=32 THREADS=1
#        WS_COUNT=5000 WS_RATE=1000 SERVER_THREADS=2)
# For the 10^6-request memory figure: DURATION=45s (at ~25k req/s).
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD_DIR=${1:-${IK6R_BUILD_DIR:-build}}
SERVER="$BUILD_DIR/backend/ik6r-server"
WS_CLIENT="$BUILD_DIR/bench/backend/ik6r-bench-ws-roundtrip"
DURATION=${DURATION:-20s}
CONNECTIONS=${CONNECTIONS:-32}
THREADS=${THREADS:-1}
for f in "$SERVER" "$WS_CLIENT"; do [ -x "$f" ] || { echo "missing $f (build it first)" >&2; exit 1; }; done
command -v wrk >/dev/null || { echo "wrk not installed" >&2; exit 1; }

out=$(mktemp)
"$SERVER" --serial none --port 0 --io-threads "${SERVER_THREADS:-2}" >"$out" 2>/dev/null &
pid=$!
trap 'kill $pid 2>/dev/null || true; wait $pid 2>/dev/null || true; rm -f "$out"' EXIT
for _ in $(seq 200); do grep -q listening "$out" && break; sleep 0.05; done
port=$(sed -n 's/^listening on http:\/\/127.0.0.1:\([0-9]*\)$/\1/p' "$out")
[ -n "$port" ] || { echo "server did not start" >&2; exit 1; }
rss() { awk '/VmRSS/ {print $2}' /proc/$pid/status; }

# Warm-up, then the measured run.
wrk -t1 -c"$CONNECTIONS" -d3s -s bench/backend/ik_post.lua "http://127.0.0.1:$port" >/dev/null
rss_before=$(rss)
wrk -t"$THREADS" -c"$CONNECTIONS" -d"$DURATION" -s bench/backend/ik_post.lua "http://127.0.0.1:$port" | grep '^rest_ik'
rss_after=$(rss)
echo "rest_ik rss_kib before=$rss_before after=$rss_after growth_pct=$(awk -v a="$rss_before" -v b="$rss_after" 'BEGIN{printf "%.1f", (b-a)*100/a}')"
"$WS_CLIENT" 127.0.0.1 "$port" "${WS_COUNT:-5000}" "${WS_RATE:-1000}"

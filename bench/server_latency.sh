#!/usr/bin/env bash
# Service figures on loopback (bounded: a fixed number of requests, then it stops):
#  1. upload-to-result time of one mesh (default: the FanDisk .glb of ../shared, else a generated one),
#  2. status-poll latency (p50/p99 over 200 polls) while every worker is busy with long jobs.
# Usage: bench/server_latency.sh [BIN_DIR] [MESH.glb]
set -euo pipefail
bin="${1:-build/bin}"
mesh="${2:-}"
tmp=$(mktemp -d)
cleanup() { [ -n "${pid:-}" ] && kill "$pid" 2>/dev/null; wait 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT
if [ -z "$mesh" ]; then
  mesh=$(dirname "$0")/../../shared/data/corpus/fandisk/noisy_gauss_s0.20.glb
  [ -f "$mesh" ] || { "$bin/meshdenoise" -q --iterations 0 "$(dirname "$0")/../examples/noisy_octahedron.off" "$tmp/m.glb"; mesh="$tmp/m.glb"; }
fi
"$bin/meshdenoise" -q --iterations 0 "$(dirname "$0")/../examples/noisy_octahedron.off" "$tmp/small.glb"
"$bin/meshdenoise-server" --port 0 --workers 2 --data-dir "$tmp/data" > "$tmp/out" 2> "$tmp/log" &
pid=$!
for _ in $(seq 100); do grep -q "listening on" "$tmp/out" 2>/dev/null && break; sleep 0.05; done
S=$(grep -o 'http://[0-9.:]*' "$tmp/out")
echo "machine: $(nproc) cores, $(uname -m); server: 2 workers x 1 thread; mesh: $mesh"

start=$(date +%s.%N)
id=$(curl -s -X POST --data-binary @"$mesh" -H 'Content-Type: model/gltf-binary' "$S/v1/jobs" | sed -E 's/.*"id":"([0-9a-f]{32})".*/\1/')
curl -s -N "$S/v1/jobs/$id/events" > /dev/null
curl -s -o "$tmp/result.glb" "$S/v1/jobs/$id/result"
end=$(date +%s.%N)
core=$(curl -s "$S/v1/jobs/$id" | sed -E 's/.*"denoise":([0-9.e-]+).*/\1/')
printf 'upload to result: %.3f s (core %.3f s, result %d bytes)\n' "$(echo "$end - $start" | bc)" "$core" "$(stat -c %s "$tmp/result.glb")"

# Keep both workers busy with long jobs, then poll.
for _ in 1 2; do
  curl -s -X POST --data-binary @"$mesh" -H 'Content-Type: model/gltf-binary' "$S/v1/jobs?iterations=1000" > "$tmp/busy.json"
done
busy=$(sed -E 's/.*"id":"([0-9a-f]{32})".*/\1/' "$tmp/busy.json")
sleep 0.5
curl -s "$S/metrics" | grep -q 'meshdenoise_jobs{state="running"} 2' && echo "workers busy: 2 of 2"
for _ in $(seq 200); do curl -s -o /dev/null -w '%{time_total}\n' "$S/v1/jobs/$busy"; done | sort -n > "$tmp/lat"
p50=$(sed -n '100p' "$tmp/lat"); p99=$(sed -n '198p' "$tmp/lat"); max=$(tail -1 "$tmp/lat")
printf 'status poll while busy (200 polls, new connection each): p50 %.2f ms, p99 %.2f ms, max %.2f ms\n' \
  "$(echo "$p50 * 1000" | bc)" "$(echo "$p99 * 1000" | bc)" "$(echo "$max * 1000" | bc)"

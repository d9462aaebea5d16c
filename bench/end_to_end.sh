#!/usr/bin/env bash
# A job through the server against the CLI on the same file with the same threads: generated
# noisy cubes as .glb (default 1M and 3.7M triangles, bench/io), each round the CLI's whole run
# (glb -> glb) and then upload to downloaded result through a server of one worker, back to back
# so that both land in the same spell of a shared machine. Bounded: ROUNDS rounds per mesh, then
# the server is stopped. Prints one Markdown row per round: the two wall times, their ratio, and
# the job's own seconds (queued, run: read to written, denoise: the method with saliency).
# Usage: bench/end_to_end.sh [BIN_DIR] [THREADS] [ROUNDS] [GRID...]   (12 GRID^2 triangles)
set -euo pipefail
bin="${1:-build/bin}"
threads="${2:-1}"
rounds="${3:-3}"
grids=("${@:4}")
[ ${#grids[@]} -gt 0 ] || grids=(289 555)
bench_dir="$(dirname "$bin")/bench"
tmp=$(mktemp -d)
cleanup() { [ -n "${pid:-}" ] && kill "$pid" 2>/dev/null; wait 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT

"$bin/meshdenoise-server" --port 0 --workers 1 --threads-per-job "$threads" --data-dir "$tmp/data" \
  > "$tmp/out" 2> "$tmp/log" &
pid=$!
for _ in $(seq 100); do grep -q "listening on" "$tmp/out" 2>/dev/null && break; sleep 0.05; done
S=$(grep -o 'http://[0-9.:]*' "$tmp/out")
now() { date +%s.%N; }
seconds_of() { sed -E "s/.*\"$1\":([0-9.e-]+).*/\1/"; }

echo "bench/end_to_end: $(nproc) cores; CLI --threads $threads; server --workers 1 --threads-per-job $threads"
echo
echo "| triangles | round | CLI s | server s | server / CLI | queued s | run s | denoise s |"
echo "|---|---|---|---|---|---|---|---|"
for grid in "${grids[@]}"; do
  rm -f "$tmp"/scan.*
  "$bench_dir/io" --grid "$grid" --keep "$tmp" > /dev/null
  for round in $(seq "$rounds"); do
    start=$(now)
    "$bin/meshdenoise" -q --threads "$threads" "$tmp/scan.glb" "$tmp/cli.glb"
    cli=$(echo "$(now) - $start" | bc)
    start=$(now)
    id=$(curl -sf -X POST --data-binary @"$tmp/scan.glb" -H 'Content-Type: model/gltf-binary' "$S/v1/jobs" |
      sed -E 's/.*"id":"([0-9a-f]{32})".*/\1/')
    curl -s -N "$S/v1/jobs/$id/events" > /dev/null  # the stream ends with the job
    curl -sf -o "$tmp/server.glb" "$S/v1/jobs/$id/result"
    server=$(echo "$(now) - $start" | bc)
    job=$(curl -sf "$S/v1/jobs/$id")
    printf '| %d | %d | %.2f | %.2f | %.2fx | %.2f | %.2f | %.2f |\n' $((12 * grid * grid)) "$round" "$cli" \
      "$server" "$(echo "$server / $cli" | bc -l)" "$(seconds_of queued <<< "$job")" \
      "$(seconds_of run <<< "$job")" "$(seconds_of denoise <<< "$job")"
    cmp -s "$tmp/cli.glb" "$tmp/server.glb" || echo "(the server's result differs from the CLI's)"
    curl -s -X DELETE -o /dev/null "$S/v1/jobs/$id"
  done
done

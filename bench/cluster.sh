#!/usr/bin/env bash
# The cluster's figures (bench/load on the real servers over loopback, every result checked):
#  1. completed jobs per second and upload-to-result p50/p99 for one server on the disk store and
#     for 1, 2 and 3 replicas on one PostgreSQL (a private, durable server bench/load starts);
#     200 small jobs from 16 clients, 2 workers per replica. The replicas share this machine's
#     cores: the figures show what the shared store costs and that nothing is lost or serialised,
#     not how a cluster of machines scales.
#  2. the PostgreSQL store's overhead against the disk store for one server, one client, one job
#     at a time, in alternating runs (the machine is shared and noisy: compare within a pair):
#     the FanDisk (../shared, skipped when absent) and a 2.1M-triangle generated octahedron.
# Usage: bench/cluster.sh [BUILD_DIR]   (about 12 minutes on 2 cores)
set -euo pipefail
build="${1:-build}"
load="$build/bench/load"
echo "machine: $(nproc) cores; $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"

echo "== 1. 200 jobs from 16 clients (8 small meshes), 2 workers per server"
for replicas in 0 1 2 3; do
  "$load" --jobs 200 --clients 16 --workers 2 --replicas "$replicas" | grep -E "^load:|^throughput|^accepted|^status polls"
done

# One job at a time: the p50 of `jobs` uploads to result, disk then PostgreSQL, `pairs` times.
overhead() {
  local name="$1" mesh="$2" jobs="$3" pairs="$4" disk pg
  echo "== 2. store overhead, $name ($jobs jobs per run, one client, one worker)"
  for _ in $(seq "$pairs"); do
    disk=$("$load" --jobs "$jobs" --clients 1 --pollers 0 --followers 0 --workers 1 --mesh "$mesh" |
      sed -nE 's/.*p50 ([0-9.]+) s.*/\1/p')
    pg=$("$load" --jobs "$jobs" --clients 1 --pollers 0 --followers 0 --workers 1 --replicas 1 --mesh "$mesh" |
      sed -nE 's/.*p50 ([0-9.]+) s.*/\1/p')
    awk -v d="$disk" -v p="$pg" 'BEGIN { printf "  disk %.3f s, postgresql %.3f s: %+.1f %%\n", d, p, 100 * (p / d - 1) }'
  done
}
fandisk="$(dirname "$0")/../../shared/data/corpus/fandisk/noisy_gauss_s0.20.glb"
if [ -f "$fandisk" ]; then overhead "FanDisk (12,946 triangles)" "$fandisk" 20 5; else echo "== 2. FanDisk: ../shared is absent, skipped"; fi
overhead "octahedron, 2,097,152 triangles" "octahedron:9" 2 2

#!/usr/bin/env bash
# The cluster's figures (bench/load on the real servers over loopback, every result checked):
#  1. completed jobs per second and upload-to-result p50/p99 for one server on the disk store and
#     for 1, 2 and 3 replicas on one PostgreSQL (a private, durable server bench/load starts);
#     200 small jobs from 16 clients, 2 workers per replica. The replicas share this machine's
#     cores: the figures show what the shared store costs and that nothing is lost or serialised,
#     not how a cluster of machines scales.
#  2. the PostgreSQL store's overhead against the disk store for one server, one client, one job
#     at a time, in alternating runs: what each adds outside the method (upload to result minus
#     the method's own seconds; the compute's noise on a shared machine cancels out of it), the
#     difference as a share of the disk store's upload-to-result time:
#     the FanDisk (../shared, skipped when absent) and a 2.1M-triangle generated octahedron.
# Usage: bench/cluster.sh [BUILD_DIR]   (about 12 minutes on 2 cores)
set -euo pipefail
build="${1:-build}"
load="$build/bench/load"
echo "machine: $(nproc) cores; $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"

echo "== 1. 200 jobs from 16 clients (8 small meshes), 2 workers per server"
for replicas in 0 1 2 3; do
  "$load" --jobs 200 --clients 16 --workers 2 --replicas "$replicas" | grep -E "^load:|^throughput|^accepted|^status polls|FAILED" || true
done

# One job at a time: the p50 of `jobs` uploads to result, disk then PostgreSQL, `pairs` times.
overhead() {
  local name="$1" mesh="$2" jobs="$3" pairs="$4" disk pg
  echo "== 2. store overhead, $name ($jobs jobs per run, one client, one worker)"
  for _ in $(seq "$pairs"); do
    # A failed check (a wrong result, memory not back to its baseline) is printed, not fatal.
    disk=$("$load" --jobs "$jobs" --clients 1 --pollers 0 --followers 0 --workers 1 --mesh "$mesh" || true)
    pg=$("$load" --jobs "$jobs" --clients 1 --pollers 0 --followers 0 --workers 1 --replicas 1 --mesh "$mesh" || true)
    printf '%s\n%s\n' "$disk" "$pg" | grep FAILED | sed 's/^/  /' || true
    # The overhead: what PostgreSQL adds outside the method, against the disk store's whole time.
    awk -v d="$(sed -nE 's/^throughput.*p50 ([0-9.]+) s.*/\1/p' <<< "$disk")" \
      -v od="$(sed -nE 's/^outside the method: p50 ([0-9.]+) s.*/\1/p' <<< "$disk")" \
      -v p="$(sed -nE 's/^throughput.*p50 ([0-9.]+) s.*/\1/p' <<< "$pg")" \
      -v op="$(sed -nE 's/^outside the method: p50 ([0-9.]+) s.*/\1/p' <<< "$pg")" \
      'BEGIN { printf "  upload to result: disk %.3f s, postgresql %.3f s; outside the method: disk %.3f s, postgresql %.3f s: %+.1f %% of the disk store'"'"'s time\n", d, p, od, op, 100 * (op - od) / d }'
  done
}
fandisk="$(dirname "$0")/../../shared/data/corpus/fandisk/noisy_gauss_s0.20.glb"
if [ -f "$fandisk" ]; then overhead "FanDisk (12,946 triangles)" "$fandisk" 20 5; else echo "== 2. FanDisk: ../shared is absent, skipped"; fi
overhead "octahedron, 2,097,152 triangles" "octahedron:9" 1 3

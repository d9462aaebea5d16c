#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) in build-fuzz/ and runs each for
# SECONDS (default 600), seeded with tests/fuzz/corpus/<target>/ and, when present, the files of
# ../shared/data of that format. Prints executions per target. Each target runs its whole time
# (libFuzzer's fork mode goes on past a crash); every crashing input is left in
# build-fuzz/crashes/<target>/ (copy it to tests/fuzz/corpus/<target>/ once fixed, so the normal
# test suite replays it from then on).
#   tests/fuzz/run.sh [SECONDS] [TARGET...]     targets: glb gltf drc off ply obj request http
set -uo pipefail
cd "$(dirname "$0")/../.."
SECONDS_EACH=${1:-600}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(glb gltf drc off ply obj request http)

bash scripts/setup.sh --fuzz >/dev/null
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
  -DMESHDENOISE_FUZZ=ON -DMESHDENOISE_BUILD_BENCH=OFF >/dev/null || exit 1
cmake --build build-fuzz -j"$(nproc)" --target $(printf 'fuzz_%s ' "${TARGETS[@]}") >/dev/null || exit 1

SHARED=../shared/data
declare -A EXTENSIONS=([glb]=glb [gltf]=gltf [drc]=drc [off]=off [ply]=ply [obj]=obj [request]=off [http]=none)
status=0
printf '| target | seconds | executions | exec/s | corpus | crashes |\n|---|---|---|---|---|---|\n' > build-fuzz/summary.md
for t in "${TARGETS[@]}"; do
  corpus=build-fuzz/corpus/$t crashes=build-fuzz/crashes/$t
  mkdir -p "$corpus" "$crashes"
  cp -n tests/fuzz/corpus/$t/* "$corpus"/ 2>/dev/null
  if [ -d "$SHARED" ] && [ "$t" != request ] && [ "$t" != http ]; then
    find "$SHARED" -name "*.${EXTENSIONS[$t]}" -size -1M -exec cp -n {} "$corpus"/ \; 2>/dev/null
  elif [ ! -d "$SHARED" ]; then
    echo "note: $SHARED is absent; $t starts from tests/fuzz/corpus only"
  fi
  log=build-fuzz/$t.log
  ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    ./build-fuzz/bin/fuzz_$t "$corpus" -max_total_time="$SECONDS_EACH" -timeout=20 -rss_limit_mb=2048 \
    -malloc_limit_mb=1024 -max_len=262144 -fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1 \
    -artifact_prefix="$crashes/" >"$log" 2>&1
  rc=$?
  runs=$(grep -oE '^#[0-9]+' "$log" | tail -1 | tr -d '#')
  found=$(find "$crashes" -type f | wc -l)
  rate=$(( ${runs:-0} / (SECONDS_EACH > 0 ? SECONDS_EACH : 1) ))
  printf '| %s | %s | %s | %s | %s | %s |\n' "$t" "$SECONDS_EACH" "${runs:-?}" "$rate" "$(ls "$corpus" | wc -l)" "$found" >> build-fuzz/summary.md
  if [ $rc -ne 0 ] || [ "$found" -gt 0 ]; then
    echo "fuzz_$t: exit $rc, $found crashing input(s) in $crashes (log: $log)"
    status=1
  fi
done
cat build-fuzz/summary.md
exit $status

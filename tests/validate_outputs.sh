#!/usr/bin/env bash
# Everything the writers produce, checked by independent tools: the Khronos glTF validator for
# every .glb/.gltf, Google's draco3d for every Draco stream (.drc and KHR_draco_mesh_compression).
# Skips (exit 77) when node or the npm tools are missing. Usage: validate_outputs.sh BIN_DIR SOURCE_DIR
set -euo pipefail
bin="$1/meshdenoise"
src="$2"
if ! command -v node >/dev/null || [ ! -d "$src/node_modules/gltf-validator" ] || [ ! -d "$src/node_modules/draco3d" ]; then
  echo "SKIP: node or node_modules (npm ci) missing: the validator checks cannot run"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
shared="${MESHDENOISE_SHARED_DIR:-$src/../shared}"
inputs=()
if [ -d "$shared/data" ]; then
  c="$shared/data/corpus" e="$shared/data/external"
  inputs+=("$c/fandisk/noisy_gauss_s0.20.glb" "$c/fandisk/noisy_gauss_s0.20.drc" "$c/cube_split/noisy_gauss_s0.20_split.glb"
           "$c/bunny/noisy_gauss_s0.30.off" "$e/draco/KhronosSampleModels/Duck/glTF_Binary/Duck.glb"
           "$e/draco/Box/glTF_Binary/Box_Draco.glb" "$e/khronos-sample/MeshPrimitiveModes.gltf"
           "$e/khronos-sample/SimpleSparseAccessor.gltf" "$e/generated-probes/duck_draco.glb"
           "$e/generated-probes/salient.glb")
else
  echo "note: ../shared is absent; validating outputs of a generated mesh only"
fi
printf 'OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n' > "$tmp/tet.off"
inputs+=("$tmp/tet.off")
pass=0 fail=0
n=0
for f in "${inputs[@]}"; do
  n=$((n + 1))
  "$bin" -q --iterations 10 "$f" "$tmp/$n.glb"
  "$bin" -q --iterations 10 "$f" "$tmp/$n.gltf"
  "$bin" -q --iterations 10 --draco "$f" "$tmp/${n}_draco.glb"
  "$bin" -q --iterations 10 "$f" "$tmp/$n.drc"
  "$bin" -q --iterations 5 "$tmp/$n.glb" "$tmp/${n}_again.glb"  # replaced data dropped, references renumbered
done
if node "$src/tests/tools/validate_gltf.mjs" "$tmp"/*.glb "$tmp"/*.gltf > "$tmp/report.txt"; then
  pass=$((pass + $(wc -l < "$tmp/report.txt")))
else
  grep -v '"errors":0' "$tmp/report.txt"; fail=$((fail + 1))
fi
for d in "$tmp"/*.drc "$tmp"/*_draco.glb; do
  if out=$(node "$src/tests/tools/check_draco.mjs" "$d") && [[ "$out" == *'"name":"_SALIENCY"'* ]] \
     && [[ "$out" == *'"name":"_FEATURE_CLASS"'* ]] && [[ "$out" == *'"name":"_PRINCIPAL_DIR"'* ]]; then
    # Every accessor of a Draco primitive must count what the decoder gives.
    if node -e 'for (const l of require("fs").readFileSync(0,"utf8").trim().split("\n")) { const d = JSON.parse(l);
        if (d.accessor_counts && Object.values(d.accessor_counts).some(c => c !== d.points)) process.exit(1); }' <<< "$out"; then
      pass=$((pass + 1))
    else
      echo "FAIL: accessor counts differ from decoded points in $d"; fail=$((fail + 1))
    fi
  else
    echo "FAIL: draco3d could not read the saliency attributes of $d: $out"; fail=$((fail + 1))
  fi
done
echo "validated $n inputs x 5 outputs"
echo "validate: $pass passed, $fail failed"
[ "$fail" -eq 0 ]

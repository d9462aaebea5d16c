#!/usr/bin/env bash
# Installs, builds and runs meshdenoise on its embedded defaults: the HTTP service when it is
# built (server/), otherwise the CLI on the bundled example mesh.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
if [ -x build/bin/meshdenoise-server ]; then
  exec build/bin/meshdenoise-server "$@"
fi
build/bin/meshdenoise examples/noisy_octahedron.off build/noisy_octahedron_denoised.glb \
  --saliency-csv build/noisy_octahedron_saliency.csv "$@"
echo "wrote build/noisy_octahedron_denoised.glb and build/noisy_octahedron_saliency.csv"

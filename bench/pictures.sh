#!/usr/bin/env bash
# Regenerates the README's pictures in docs/images from the dev corpus: for the FanDisk and the
# bunny at sigma 0.2, the noisy input, ntf, bilateral-normal (the best published method by mean
# rank in bench/quality) and adaptive side by side, the same coloured by face-normal error against the clean
# mesh, and the feature classes of the ntf result. Usage: bench/pictures.sh [BIN_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-build/bin}"
corpus="../shared/data/corpus"
[ -d "$corpus" ] || { echo "needs ../shared/data/corpus"; exit 1; }
out=docs/images
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for shape in fandisk bunny; do
  noisy="$corpus/$shape/noisy_gauss_s0.20.off"
  "$bin/meshdenoise" -q "$noisy" "$tmp/ntf.off"
  "$bin/meshdenoise" -q --method bilateral-normal "$noisy" "$tmp/bilateral.off"
  "$bin/meshdenoise" -q --method adaptive "$noisy" "$tmp/adaptive.off"
  "$bin/meshdenoise-render" "$out/${shape}_s020.png" "$noisy" "$tmp/ntf.off" "$tmp/bilateral.off" "$tmp/adaptive.off" --size 300
  "$bin/meshdenoise-render" "$out/${shape}_s020_error.png" "$noisy" "$tmp/ntf.off" "$tmp/bilateral.off" "$tmp/adaptive.off" --size 300 \
    --color error --truth "$corpus/$shape/clean.off" --max-error 20
  "$bin/meshdenoise-render" "$out/${shape}_s020_ntf_classes.png" "$tmp/ntf.off" --size 360 --color class
  echo "wrote $out/${shape}_s020*.png"
done

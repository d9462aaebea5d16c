#!/usr/bin/env bash
# Configures and builds meshdenoise (Release, -O2) into build/ (or $BUILD_DIR); extra
# arguments go to cmake's configure step, e.g. -DMESHDENOISE_SANITIZE=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${BUILD_DIR:-build}"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$build" -j"$(nproc)"

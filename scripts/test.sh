#!/usr/bin/env bash
# Installs what the build and the tests need, builds, and runs every test (ctest).
# This is the README's test command and the whole of .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
bash scripts/build.sh -DMESHDENOISE_BUILD_TESTS=ON
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure --timeout 900

#!/usr/bin/env bash
# Installs what the build and the tests need, checks that every C++ file is formatted by
# .clang-format, builds, and runs every test (ctest); then builds
# the same tree with AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/ and runs the
# suite again there (any sanitizer report fails the run). This is the README's test command and
# the whole of .ci/run. MESHDENOISE_SKIP_SANITIZERS=1 skips the second pass.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
bash scripts/check_format.sh
bash scripts/build.sh -DMESHDENOISE_BUILD_TESTS=ON
# Two tests at a time, as many as CI's machine has cores: much of the long tests' time is spent
# waiting (on downloads, child processes, the network), and their own time bounds are made for
# the sanitizers' slowdown, which is larger than a neighbour's. The sanitizer pass took 478 s one
# at a time and 295 s two at a time on a 2-core machine with other work on it.
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure --timeout 900 -j2

if [ "${MESHDENOISE_SKIP_SANITIZERS:-0}" != 1 ]; then
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  # -O1 -g1 (line tables): about half the build time of -O2 -g, with usable sanitizer stacks.
  BUILD_DIR=build-asan bash scripts/build.sh -DCMAKE_BUILD_TYPE=None "-DCMAKE_CXX_FLAGS=-O1 -g1" \
    -DMESHDENOISE_SANITIZE=ON -DMESHDENOISE_BUILD_TESTS=ON -DMESHDENOISE_BUILD_BENCH=OFF
  # The corpus sweep and the node-side output validation re-run, slowly, code paths that the
  # other tests already drive under the sanitizers; they run in the Release pass above.
  ctest --test-dir build-asan --output-on-failure --timeout 900 -j2 -E '^(Corpus\.|validate_outputs$)'
fi

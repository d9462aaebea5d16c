#!/usr/bin/env bash
# Installs everything meshdenoise needs on a fresh Debian 12 machine (run as root or with sudo).
# Used by the README's two set-up commands, by .ci/run and by docker/Dockerfile, so that all of
# them build from the same package list.
#   scripts/setup.sh            build + runtime packages
#   scripts/setup.sh --test     also the test tools (npm packages from package-lock.json)
#   scripts/setup.sh --fuzz     also clang and its libFuzzer/sanitizer/OpenMP runtimes (tests/fuzz/run.sh)
set -euo pipefail
cd "$(dirname "$0")/.."

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive

PACKAGES=(
  cmake g++ make pkg-config ca-certificates
  libeigen3-dev libtinygltf-dev libdraco-dev draco nlohmann-json3-dev
  libspdlog-dev libcpp-httplib-dev libcli11-dev libstb-dev libpqxx-dev
  libgtest-dev libgmock-dev libbenchmark-dev curl
)

if [ "${1:-}" = "--fuzz" ]; then PACKAGES+=(clang-14 libclang-rt-14-dev libomp-14-dev); fi
# The tests start their own nginx (the reverse proxy of docker/nginx.conf) on a free port.
# clang-format: the test command fails on a file not formatted by .clang-format.
# postgresql: the tests of the cluster's store start a private server of their own (no service is
# started by the package here).
# chromium: the page's tests drive it (puppeteer-core, from npm).
if [ "${1:-}" = "--test" ]; then PACKAGES+=(nginx clang-format postgresql chromium); fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# npm packages, pinned by package-lock.json: three.js, which the build embeds in the server for
# the page, and with --test the test tools. (docker/Dockerfile runs this before the sources are
# copied in, so there is no lock file then: the image's build takes node_modules/three from the
# build context.)
if [ -f package-lock.json ]; then
  # Node 20 comes with these machines; a plain Debian 12 has none, so install Debian's there.
  if ! command -v node >/dev/null 2>&1; then
    $SUDO apt-get update -q
    $SUDO apt-get install -y -q --no-install-recommends nodejs npm
  fi
  if [ "${1:-}" = "--test" ]; then
    npm ci --no-audit --no-fund --loglevel=error
  elif [ ! -f node_modules/three/package.json ]; then
    npm ci --omit=dev --no-audit --no-fund --loglevel=error  # three only (the test tools come with --test)
  fi
fi

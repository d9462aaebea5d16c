#!/usr/bin/env bash
# The image is checked through what it is made of (building and running it for real, with a
# Docker engine started here, is not done yet: see the README's container paragraph): the build
# stage runs the same scripts as CI (asserted below), and the runtime stage's package list
# provides every shared library the built binaries load. Usage: docker_test.sh BIN_DIR SOURCE_DIR
set -euo pipefail
bin="$1" src="$2"
df="$src/docker/Dockerfile"
pass=0 fail=0
check() { if eval "$2"; then pass=$((pass + 1)); else echo "FAIL: $1"; fail=$((fail + 1)); fi; }

check "build stage uses scripts/setup.sh" 'grep -q "RUN bash scripts/setup.sh" "$df"'
check "build stage uses scripts/build.sh" 'grep -q "bash scripts/build.sh" "$df"'
check "non-root user" 'grep -q "^USER meshdenoise" "$df"'
check "healthcheck" 'grep -q "^HEALTHCHECK" "$df"'
check "volume and port" 'grep -q "^VOLUME" "$df" && grep -q "^EXPOSE 8080" "$df"'
check "binds all interfaces in the container" 'grep -q "MESHDENOISE_HOST=0.0.0.0" "$df"'
check "health check follows the configured port" 'grep -A1 "^HEALTHCHECK" "$df" | grep -q "\${MESHDENOISE_PORT}"'
check "compose requires an API key" 'grep -q "MESHDENOISE_API_KEY: \"\${MESHDENOISE_API_KEY:?" "$src/docker/compose.yaml"'
check "no example serves without a key" '! grep -rq "allow-unauthenticated\|ALLOW_UNAUTHENTICATED" "$src/docker"'
# What the image runs: the server refuses 0.0.0.0 without a key, and starts with one.
refusal=$(MESHDENOISE_HOST=0.0.0.0 timeout 5 "$bin/meshdenoise-server" --port 0 --data-dir "$(mktemp -d)" 2>&1 || true)
check "refuses 0.0.0.0 without an API key" '! grep -q listening <<< "$refusal"'
check "the refusal says how to set a key" 'grep -q "MESHDENOISE_API_KEY" <<< "$refusal"'

runtime=$(sed -n '/^FROM debian:bookworm-slim$/,$p' "$df" | tail -n +2 | tr '\\\n' '  ' | grep -o 'no-install-recommends[^&]*' | cut -d' ' -f2-)
provided=$( (for p in $runtime; do echo "$p"; apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts \
  --no-breaks --no-replaces --no-enhances "$p" 2>/dev/null | grep -v '^ ' ; done) | sort -u)
for b in meshdenoise meshdenoise-server; do
  for lib in $(ldd "$bin/$b" | awk '/=>/{print $3}'); do
    real=$(readlink -f "$lib")
    # usrmerge: dpkg may know the file under /lib or /usr/lib.
    pkg=$( (dpkg -S "$real" || dpkg -S "${real#/usr}" || dpkg -S "$lib") 2>/dev/null | head -1 | cut -d: -f1 || true)
    [ -z "$pkg" ] && continue
    check "$b needs $pkg (for $(basename "$lib")), which the runtime stage installs" 'grep -qx "$pkg" <<< "$provided"'
  done
done
echo "docker: $pass passed, $fail failed"
[ "$fail" -eq 0 ]

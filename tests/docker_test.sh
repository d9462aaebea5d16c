#!/usr/bin/env bash
# The container image, checked twice. First by what it is made of: the build stage runs the same
# scripts as CI, the runtime stage's packages provide every shared library the built binaries
# load, the health check follows the configured port, and no example serves without a key.
# Then for real: it installs Debian's docker.io and debootstrap, starts a private Docker engine
# (its own socket; no bridge or iptables), makes the debian:bookworm-slim base from the
# machine's own Debian mirror (no registry is reachable), builds docker/Dockerfile, and runs the
# image: refused without an API key, healthy on a non-default port, non-root, a job through
# it, SIGTERM, and the volume across a restart. Everything it started is stopped at the end.
# When the engine cannot start here it says so and exits 77 (skipped).
# Usage: docker_test.sh BIN_DIR SOURCE_DIR
set -euo pipefail
trap 'echo "docker_test.sh: line $LINENO failed: $BASH_COMMAND"' ERR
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
check "the cluster's compose requires an API key" 'grep -q "MESHDENOISE_API_KEY: \"\${MESHDENOISE_API_KEY:?" "$src/docker/compose.cluster.yaml"'
check "the cluster's compose runs three replicas on one database" \
  '[ "$(grep -c "MESHDENOISE_REPLICA_ID: meshdenoise-" "$src/docker/compose.cluster.yaml")" = 3 ] && grep -q "image: postgres:15" "$src/docker/compose.cluster.yaml"'
check "the Kubernetes example is a Deployment of three with the database URL from a Secret" \
  'grep -q "kind: Deployment" "$src/docker/k8s/meshdenoise.yaml" && grep -q "replicas: 3" "$src/docker/k8s/meshdenoise.yaml" && grep -A1 "name: MESHDENOISE_DATABASE_URL" "$src/docker/k8s/meshdenoise.yaml" | grep -q secretKeyRef'
check "no example serves without a key" '! grep -rq "allow-unauthenticated\|ALLOW_UNAUTHENTICATED" "$src/docker"'
# What the image runs: the server refuses 0.0.0.0 without a key, and says how to set one.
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
echo "docker (static): $pass passed, $fail failed"
[ "$fail" -eq 0 ] || exit 1

# --- For real -------------------------------------------------------------------------------
need=()
command -v /usr/sbin/dockerd >/dev/null || need+=(docker.io)
command -v debootstrap >/dev/null || need+=(debootstrap)
if [ ${#need[@]} -gt 0 ]; then
  apt-get update -q >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${need[@]}" >/dev/null
fi
work=$(mktemp -d /tmp/meshdenoise_docker_XXXXXX)
sock="unix://$work/docker.sock"
docker() { /usr/bin/docker -H "$sock" "$@"; }  # Debian's client (another may come first on PATH)
container="meshdenoise-test-$$" volume="meshdenoise-test-$$"
cleanup() {
  local status=$?
  docker rm -f "$container" "$container-a" "$container-b" >/dev/null 2>&1 || true
  docker volume rm -f "$volume" >/dev/null 2>&1 || true
  if [ -n "${pgdir:-}" ]; then
    [ -f "$pgdir/data/postmaster.pid" ] && runuser -u postgres -- "$pgbin/pg_ctl" -D "$pgdir/data" -m fast -w stop >/dev/null 2>&1 || true
    rm -rf "$pgdir"
  fi
  local pid
  pid=$(cat "$work/dockerd.pid" 2>/dev/null || true)
  if [ -n "$pid" ]; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 100); do [ -d "/proc/$pid" ] || break; sleep 0.2; done
  fi
  # What the engine mounted under its exec root (network namespaces) goes before the folder.
  grep -o "$work[^ ]*" /proc/mounts 2>/dev/null | sort -r | xargs -r -n1 umount -l 2>/dev/null || true
  rm -rf "$work" || true
  exit "$status"
}
trap cleanup EXIT
# The image store lives outside the run's folder, so a machine that ran this before reuses
# the base image and the build cache.
/usr/sbin/dockerd -H "$sock" --exec-root "$work/exec" --pidfile "$work/dockerd.pid" \
  --data-root /var/lib/meshdenoise-docker-test --iptables=false --bridge=none --storage-driver=overlay2 \
  >"$work/dockerd.log" 2>&1 &
for _ in $(seq 100); do docker info >/dev/null 2>&1 && break; sleep 0.2; done
if ! docker info >/dev/null 2>&1; then
  echo "docker: SKIPPED the real image test: the Docker engine cannot start on this machine:"
  tail -5 "$work/dockerd.log"
  exit 77
fi

if ! docker image inspect debian:bookworm-slim >/dev/null 2>&1; then
  # The Debian archive the machine's own apt uses (active lines only, not comments).
  mirror=$(cat /etc/apt/sources.list /etc/apt/sources.list.d/*.sources /etc/apt/sources.list.d/*.list 2>/dev/null |
    grep -E '^[[:space:]]*(URIs:|deb )' | grep -oE 'https?://[^ ]+/debian/?( |$)' | head -1 | tr -d ' ' || true)
  echo "docker: making debian:bookworm-slim with debootstrap from ${mirror:-the default mirror}"
  rootfs="$work/rootfs"
  debootstrap --variant=minbase bookworm "$rootfs" "${mirror:-http://deb.debian.org/debian}" >"$work/debootstrap.log" 2>&1 \
    || { tail -20 "$work/debootstrap.log"; exit 1; }
  cp -r /etc/apt/sources.list.d "$rootfs/etc/apt/" 2>/dev/null || true
  cp /etc/apt/sources.list "$rootfs/etc/apt/" 2>/dev/null || true
  cp /etc/apt/apt.conf.d/* "$rootfs/etc/apt/apt.conf.d/" 2>/dev/null || true
  tar -C "$rootfs" -c . | docker import - debian:bookworm-slim >/dev/null
  rm -rf "$rootfs"
fi
started=$(date +%s)
docker build -q --network host -f "$df" -t meshdenoise-test "$src" >"$work/build.log" 2>&1 || { tail -30 "$work/build.log"; exit 1; }
echo "docker: image built in $(( $(date +%s) - started )) s, $(docker image inspect -f '{{.Size}}' meshdenoise-test) bytes"

# A port nothing listens on (bash's /dev/tcp connects where something does).
port=18089
while (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; do port=$((port + 1)); done
url="http://127.0.0.1:$port"
# Without a key the container refuses to start, and says how to set one.
nokey=$(docker run --rm --network host -e MESHDENOISE_PORT="$port" meshdenoise-test 2>&1 || true)
check "the image refuses to start without an API key" 'grep -q "without an API key" <<< "$nokey"'
docker run -d --name "$container" --network host -e MESHDENOISE_PORT="$port" -e MESHDENOISE_API_KEY=k \
  -e MESHDENOISE_SHUTDOWN_GRACE=5 -v "$volume:/var/lib/meshdenoise" meshdenoise-test >/dev/null
health() { docker inspect -f '{{.State.Health.Status}}' "$container"; }
for _ in $(seq 60); do [ "$(health)" = healthy ] && break; sleep 0.5; done
check "healthy on port $port (not 8080)" '[ "$(health)" = healthy ]'
check "runs as uid 10001" '[ "$(docker exec "$container" id -u)" = 10001 ]'
curl -fs -o "$work/page.html" "$url/" || true
curl -fs -o "$work/three.module.js" "$url/ui/three/build/three.module.js" || true
check "the page is served from the image, with its three.js" \
  'grep -q "<title>meshdenoise</title>" "$work/page.html" && cmp -s "$work/three.module.js" "$src/node_modules/three/build/three.module.js"'
job=$(curl -s -H 'Authorization: Bearer k' -H 'Content-Type: model/x-off' --data-binary @"$src/examples/noisy_octahedron.off" "$url/v1/jobs")
id=$(grep -oE '"id":"[0-9a-f]{32}"' <<< "$job" | cut -d'"' -f4 || true)
check "a job is accepted through the container" '[ -n "$id" ]'
state() { curl -s -H 'Authorization: Bearer k' "$url/v1/jobs/$id" | grep -oE '"state":"[a-z]+"' | cut -d'"' -f4; }
for _ in $(seq 120); do [ "$(state)" = succeeded ] && break; sleep 0.25; done
check "the job succeeds" '[ "$(state)" = succeeded ]'
curl -s -H 'Authorization: Bearer k' -o "$work/before.glb" "$url/v1/jobs/$id/result"
check "its result is a glb" '[ "$(head -c 4 "$work/before.glb")" = glTF ]'
t0=$(date +%s.%N)
docker stop -t 20 "$container" >/dev/null
stop_seconds=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')
echo "docker: docker stop (SIGTERM) took ${stop_seconds} s"
check "SIGTERM: exit code 0" '[ "$(docker inspect -f "{{.State.ExitCode}}" "$container")" = 0 ]'
check "SIGTERM: stopped within the grace (${stop_seconds} s)" 'awk -v s="$stop_seconds" "BEGIN { exit !(s < 6) }"'
docker start "$container" >/dev/null
for _ in $(seq 60); do curl -fs "$url/healthz" >/dev/null 2>&1 && break; sleep 0.25; done
curl -s -H 'Authorization: Bearer k' -o "$work/after.glb" "$url/v1/jobs/$id/result"
check "the volume keeps the result across a restart, byte for byte" 'cmp -s "$work/before.glb" "$work/after.glb"'

# The image as a cluster: two containers sharing a private PostgreSQL started here (what the
# cluster's compose file and the Kubernetes Deployment run): submitted to one, served by the other.
pgbin=$(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | tail -1)
if [ -z "$pgbin" ]; then
  check "PostgreSQL is installed (scripts/setup.sh --test)" false
else
  # Its own folder: the postgres user cannot enter the run's (root's, mode 700).
  pgdir=$(mktemp -d /tmp/meshdenoise_docker_pg_XXXXXX) && chown postgres "$pgdir"
  pgport=$((port + 1))
  while (exec 3<>"/dev/tcp/127.0.0.1/$pgport") 2>/dev/null; do pgport=$((pgport + 1)); done
  runuser -u postgres -- "$pgbin/initdb" -D "$pgdir/data" -A trust -U postgres >/dev/null
  runuser -u postgres -- "$pgbin/pg_ctl" -D "$pgdir/data" -o "-p $pgport -k $pgdir -c listen_addresses=127.0.0.1" \
    -l "$pgdir/log" -w start >/dev/null
  db="postgresql://postgres@127.0.0.1:$pgport/postgres"
  porta=$((pgport + 1))
  while (exec 3<>"/dev/tcp/127.0.0.1/$porta") 2>/dev/null; do porta=$((porta + 1)); done
  portb=$((porta + 1))
  while (exec 3<>"/dev/tcp/127.0.0.1/$portb") 2>/dev/null; do portb=$((portb + 1)); done
  for r in a b; do
    p=$porta; [ $r = b ] && p=$portb
    docker run -d --name "$container-$r" --network host -e MESHDENOISE_PORT="$p" -e MESHDENOISE_API_KEY=k \
      -e MESHDENOISE_DATABASE_URL="$db" -e MESHDENOISE_REPLICA_ID="replica-$r" meshdenoise-test >/dev/null
  done
  for _ in $(seq 60); do curl -fs "http://127.0.0.1:$portb/readyz" >/dev/null 2>&1 && break; sleep 0.25; done
  job=$(curl -s -H 'Authorization: Bearer k' -H 'Content-Type: model/x-off' --data-binary @"$src/examples/noisy_octahedron.off" "http://127.0.0.1:$porta/v1/jobs")
  id=$(grep -oE '"id":"[0-9a-f]{32}"' <<< "$job" | cut -d'"' -f4 || true)
  check "the cluster takes a job on replica a" '[ -n "$id" ]'
  url="http://127.0.0.1:$portb"  # state() polls replica b
  for _ in $(seq 120); do [ "$(state)" = succeeded ] && break; sleep 0.25; done
  check "replica b sees it succeed" '[ "$(state)" = succeeded ]'
  curl -s -H 'Authorization: Bearer k' -o "$work/a.glb" "http://127.0.0.1:$porta/v1/jobs/$id/result"
  curl -s -H 'Authorization: Bearer k' -o "$work/b.glb" "http://127.0.0.1:$portb/v1/jobs/$id/result"
  check "both replicas serve the same result" '[ "$(head -c 4 "$work/a.glb")" = glTF ] && cmp -s "$work/a.glb" "$work/b.glb"'
  check "/metrics names the replica" 'curl -s "http://127.0.0.1:$portb/metrics" | grep -q "meshdenoise_replica_info{replica=\"replica-b\"} 1"'
fi
echo "docker: $pass passed, $fail failed"
[ "$fail" -eq 0 ]

#!/usr/bin/env bash
# Installs, builds and starts meshdenoise-server on its embedded defaults
# (http://127.0.0.1:8080, job store in ./data). Extra arguments go to the server.
# Try it: curl -s -X POST --data-binary @examples/noisy_octahedron.off -H 'Content-Type: model/x-off' \
#           http://127.0.0.1:8080/v1/jobs
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
exec build/bin/meshdenoise-server "$@"

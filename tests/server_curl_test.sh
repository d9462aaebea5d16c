#!/usr/bin/env bash
# The README's curl examples, run as printed against a real server on a free loopback port.
# Usage: server_curl_test.sh BIN_DIR
set -euo pipefail
bin="$1"
tmp=$(mktemp -d)
cleanup() { [ -n "${pid:-}" ] && kill "$pid" 2>/dev/null; wait 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT
pass=0 fail=0
check() { if eval "$2"; then pass=$((pass + 1)); else echo "FAIL: $1"; fail=$((fail + 1)); fi; }

# A noisy test mesh from the CLI (OFF in, GLB out), so ../shared is not needed.
printf 'OFF\n6 8 0\n1.02 0 0\n-1 0.01 0\n0 1 0\n0 -0.98 0.02\n0 0 1\n0.01 0 -1\n3 0 2 4\n3 2 1 4\n3 1 3 4\n3 3 0 4\n3 2 0 5\n3 1 2 5\n3 3 1 5\n3 0 3 5\n' > "$tmp/in.off"
"$bin/meshdenoise" -q --iterations 0 "$tmp/in.off" "$tmp/scan.glb"
"$bin/meshdenoise" -q --iterations 0 "$tmp/in.off" "$tmp/scan.drc"

"$bin/meshdenoise-server" --port 0 --data-dir "$tmp/data" > "$tmp/out" 2> "$tmp/log" &
pid=$!
for _ in $(seq 100); do grep -q "listening on" "$tmp/out" 2>/dev/null && break; sleep 0.05; done
S=$(grep -o 'http://[0-9.:]*' "$tmp/out")

# --- the README's examples (with $S for http://127.0.0.1:8080) ---
job=$(curl -s -X POST --data-binary @"$tmp/scan.glb" -H 'Content-Type: model/gltf-binary' "$S/v1/jobs?crease_angle=10&iterations=40")
id=$(sed -E 's/.*"id":"([0-9a-f]{32})".*/\1/' <<< "$job")
check "submit gives an id" '[ ${#id} -eq 32 ]'
curl -s -N "$S/v1/jobs/$id/events" > "$tmp/events"
check "SSE ends with succeeded" 'grep -q "^event: succeeded" "$tmp/events"'
check "status" 'curl -s "$S/v1/jobs/$id" | grep -q "\"state\":\"succeeded\""'
curl -s -o "$tmp/clean.glb" -D "$tmp/headers" "$S/v1/jobs/$id/result"
check "result is a GLB" '[ "$(head -c 4 "$tmp/clean.glb")" = "glTF" ] && grep -qi "content-type: model/gltf-binary" "$tmp/headers"'
job2=$(curl -s -F file=@"$tmp/scan.glb" -F iterations=20 "$S/v1/jobs")
check "multipart upload" '[[ "$job2" == *"\"iterations\":20"* ]]'
check "drc upload" 'curl -s -X POST --data-binary @"$tmp/scan.drc" -H "Content-Type: application/x-draco" "$S/v1/jobs" | grep -q "\"format\":\"drc\""'
curl -s -X POST --data-binary @"$tmp/scan.glb" -H 'Content-Type: model/gltf-binary' "$S/v1/denoise?output=gltf" -o "$tmp/clean.gltf"
check "synchronous denoise" 'grep -q "_SALIENCY" "$tmp/clean.gltf"'
id2=$(sed -E 's/.*"id":"([0-9a-f]{32})".*/\1/' <<< "$job2")
curl -s -N "$S/v1/jobs/$id2/events" > /dev/null
check "delete a finished job" '[ "$(curl -s -o /dev/null -w "%{http_code}" -X DELETE "$S/v1/jobs/$id2")" = 204 ]'
check "info" 'curl -s "$S/v1/info" | grep -q "\"crease_angle\""'
check "healthz" 'curl -sf "$S/healthz" > /dev/null'
check "readyz" 'curl -sf "$S/readyz" > /dev/null'
check "metrics" 'curl -s "$S/metrics" | grep -q "^meshdenoise_queue_depth 0"'
# A retry with the same Idempotency-Key names the first job (200), a new key makes a job (202).
code_of() { curl -s -o /dev/null -w "%{http_code}" -X POST --data-binary @"$tmp/scan.glb" -H 'Content-Type: model/gltf-binary' -H "Idempotency-Key: $1" "$S/v1/jobs"; }
check "idempotency key: first" '[ "$(code_of scan-0042)" = 202 ]'
check "idempotency key: retry" '[ "$(code_of scan-0042)" = 200 ]'
check "taubin with its own parameters" 'curl -s --data-binary @"$tmp/scan.glb" -H "Content-Type: model/gltf-binary" "$S/v1/jobs?method=taubin&lambda=0.5&mu=-0.53" | grep -q "\"mu\":-0.53"'
check "problem document" 'curl -s -X POST --data-binary @"$tmp/scan.glb" -H "Content-Type: text/plain" "$S/v1/jobs" | grep -q "\"status\":415"'
check "request log has ids" 'grep -Eq "[0-9a-f]{16} POST /v1/jobs 202" "$tmp/log"'
kill -TERM "$pid"
wait "$pid"; rc=$?
pid=""
check "SIGTERM exits 0" '[ $rc -eq 0 ]'
# --log-json: every line is one JSON object.
"$bin/meshdenoise-server" --port 0 --data-dir "$tmp/data2" --log-json > "$tmp/out2" 2> "$tmp/log2" &
pid=$!
for _ in $(seq 100); do grep -q "listening on" "$tmp/out2" 2>/dev/null && break; sleep 0.05; done
S2=$(grep -o 'http://[0-9.:]*' "$tmp/out2")
curl -s "$S2/healthz" > /dev/null
kill -TERM "$pid"; wait "$pid" || true; pid=""
check "JSON log lines" '[ "$(grep -cv "^{\"time\":\".*}$" "$tmp/log2")" -eq 0 ] && grep -q "\"http\":{" "$tmp/log2"'
echo "curl: $pass passed, $fail failed"
[ "$fail" -eq 0 ]

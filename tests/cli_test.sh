#!/usr/bin/env bash
# The CLI as a user runs it: every output format, the summary line, the saliency CSV, and a
# clear message with a non-zero exit on bad input. Usage: cli_test.sh BIN_DIR
set -euo pipefail
bin="$1/meshdenoise"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
check() { if eval "$2"; then pass=$((pass + 1)); else echo "FAIL: $1"; fail=$((fail + 1)); fi; }

# An octahedron with slightly moved vertices, written by hand.
cat > "$tmp/in.off" <<'END_OFF'
OFF
6 8 0
1.02 0 0
-1 0.01 0
0 1 0
0 -0.98 0.02
0 0 1
0.01 0 -1
3 0 2 4
3 2 1 4
3 1 3 4
3 3 0 4
3 2 0 5
3 1 2 5
3 3 1 5
3 0 3 5
END_OFF
# The default method (adaptive) stops by itself, so its count of rounds is not fixed; ntf runs
# exactly the iterations asked for.
for ext in glb gltf drc off ply obj; do
  out=$("$bin" "$tmp/in.off" "$tmp/out.$ext" --iterations 5)
  check "summary for .$ext" '[[ "$out" == *"6 vertices"*"8 faces"*" iterations"* ]]'
  check "file .$ext written" '[ -s "$tmp/out.$ext" ]'
done
out=$("$bin" "$tmp/in.off" "$tmp/ntf.glb" --method ntf --iterations 5)
check "ntf runs the iterations asked for" '[[ "$out" == *"6 vertices"*"8 faces"*"5 iterations"* ]]'
"$bin" -q "$tmp/out.glb" "$tmp/again.off" --saliency-csv "$tmp/s.csv"
check "csv header" '[ "$(head -1 "$tmp/s.csv")" = "vertex,s_surface,s_crease,s_corner,class,class_name,dir_x,dir_y,dir_z" ]'
check "csv rows" '[ "$(wc -l < "$tmp/s.csv")" -eq 7 ]'
"$bin" -q "$tmp/out.drc" "$tmp/from_drc.glb" --draco
check "drc -> draco glb" '[ -s "$tmp/from_drc.glb" ]'

# meshdenoise-render: PNGs of one and of two meshes, coloured by class and by error.
render="$1/meshdenoise-render"
"$render" "$tmp/one.png" "$tmp/out.glb" --size 128
"$render" "$tmp/two.png" "$tmp/in.off" "$tmp/out.off" --size 128 --color error --truth "$tmp/in.off"
"$render" "$tmp/cls.png" "$tmp/out.off" --size 128 --color class
png_size() { od -An -tu1 -j16 -N8 "$1" | awk '{print $3*256+$4 "x" $7*256+$8}'; }  # IHDR width x height
check "render writes a PNG" '[ "$(head -c 8 "$tmp/one.png" | od -An -c | tr -d " ")" = "211PNG\r\n032\n" ]'
check "tiles side by side" '[ "$(png_size "$tmp/two.png")" = "256x128" ] && [ "$(png_size "$tmp/cls.png")" = "128x128" ]'
set +e
"$render" "$tmp/x.png" "$tmp/in.off" --color error > /dev/null 2>&1; rc_render=$?
set -e
check "error colouring needs --truth" '[ $rc_render -ne 0 ]'

printf 'glTF garbage' > "$tmp/bad.glb"
set +e
err=$("$bin" "$tmp/bad.glb" "$tmp/x.glb" 2>&1); rc=$?
err2=$("$bin" "$tmp/in.off" "$tmp/x.xyz" 2>&1); rc2=$?
err3=$("$bin" "$tmp/in.off" "$tmp/x.glb" --crease-angle 200 2>&1); rc3=$?
set -e
check "bad input exits non-zero" '[ $rc -ne 0 ] && [[ "$err" == *"meshdenoise:"*"bad.glb"* ]]'
check "unknown output format" '[ $rc2 -ne 0 ] && [[ "$err2" == *"cannot tell the format"* ]]'
check "crease angle out of range" '[ $rc3 -ne 0 ]'
echo "cli: $pass passed, $fail failed"
[ "$fail" -eq 0 ]

#!/usr/bin/env bash
# tools/detail_study.py, reduced (issue 26 item 5): one scene at 96 x 54, the truth at one ray a
# pixel, one timed frame, two tolerances, no gallery. Checks the pipeline, the files, the rows and
# that the measure ranks displacement over no detail, never a timing.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$1 src=$2 out=$3/detail_study
require_tools gnuplot python3 compare
rm -rf "$out"; mkdir -p "$out"
python3 "$src/tools/detail_study.py" --bin "$bin" --out "$out" --quick --scenes silhouette-cube --size 96 54 \
  --samples 1 --frames 1 --no-gallery >"$out/log.txt" 2>&1
check "detail_study.py --quick exits 0" test $? -eq 0
csv=$out/detail.csv
check "detail.csv has its header" grep -q '^scene,method,frame_ms,psnr,triangles,pixels_shaded,busy,pareto$' "$csv"
check "six methods: none bump normal parallax displace-2 displace-0.5" test \
  "$(awk -F, 'NR > 1 { print $2 }' "$csv" | tr '\n' ' ')" = "none bump normal parallax displace-2 displace-0.5 "
check "every PSNR in (5, 99] and every time above 0" awk -F, 'NR > 1 && !($4 > 5 && $4 <= 99 && $3 > 0) { bad = 1 } END { exit bad }' "$csv"
check "displacement at 0.5 px is nearer the truth than no detail" awk -F, '$2 == "none" { n = $4 } $2 == "displace-0.5" { d = $4 } END { exit !(d > n + 1) }' "$csv"
check "displacement at 0.5 px draws more triangles than at 2 px" awk -F, '$2 == "displace-2" { a = $5 } $2 == "displace-0.5" { b = $5 } END { exit !(b > a) }' "$csv"
check "a Pareto chart" test -s "$out/pareto_silhouette-cube.png"
check "the truth's image" test -s "$out/silhouette-cube_truth.png"
python3 "$src/tools/detail_study.py" --bin "$bin" --out "$out/x" --scenes no-such-scene >"$out/bad.txt" 2>&1
check "an unknown scene exits 2" test $? -eq 2
check "and names it" grep -q 'no-such-scene' "$out/bad.txt"

echo "$fails failed"
[ "$fails" -eq 0 ]

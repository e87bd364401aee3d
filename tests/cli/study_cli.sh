#!/usr/bin/env bash
# texview study, reduced: the accuracy sweep (--quick) and the coursework experiment (two counts,
# one frame, a small frame) run end to end and write their CSV and charts. Checks the pipeline and
# the files, never a timing.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$1 src=$2 out=$3/study
if [ -z "${DISPLAY:-}" ]; then
  exec xvfb-run -a -s "-screen 0 640x480x24" bash "$0" "$@"
fi
require_tools gnuplot
rm -rf "$out"; mkdir -p "$out"
is_png() { [ -s "$1" ] && [ "$(od -An -tx1 -N8 "$1" | tr -d ' ')" = "89504e470d0a1a0a" ]; }

# --- accuracy sweep ------------------------------------------------------------------------------
"$bin" study accuracy --quick --width 64 --height 36 --frames 1 --truth-samples 4 --out "$out/acc" >"$out/acc.txt" 2>"$out/acc.err"
check "study accuracy --quick exits 0" test $? -eq 0
csv=$out/acc/accuracy.csv
check "accuracy.csv has its header" grep -q '^scene,shading,texcoords,span,filter,segments,median_ms,geometry_psnr_all,geometry_psnr_interior,geometry_over8_all,geometry_over8_interior,triangles_in,pareto,default,seen_psnr_all,seen_psnr_interior,seen_over8_all,seen_over8_interior,msaa,max_anisotropy$' "$csv"
scenes=$(ls "$src"/assets/scenes/study/accuracy/*.json | wc -l)
check "the accuracy folder holds the seven scenes" test "$scenes" -eq 7
# The mesh scene: its file ("full") against its simplified levels ("auto"), no segment counts.
check "mesh-teapots: rows at full and at auto only" test \
  "$(awk -F, '$1 == "mesh-teapots" { print $6 }' "$csv" | sort -u | tr '\n' ' ')" = "auto full "
check "mesh-teapots: auto draws fewer triangles than full" awk -F, '$1 == "mesh-teapots" && $6 == "full" { f = $12 }
  $1 == "mesh-teapots" && $6 == "auto" { a = $12 } END { exit !(a > 0 && a < f) }' "$csv"
for f in "$src"/assets/scenes/study/accuracy/*.json; do
  name=$(basename "$f" .json)
  check "$name: a chart" is_png "$out/acc/accuracy_$name.png"
  check "$name: one default row" test "$(awk -F, -v s="$name" '$1 == s && $14 == 1' "$csv" | wc -l)" -eq 1
  check "$name: a Pareto front" test "$(awk -F, -v s="$name" '$1 == s && $13 == 1' "$csv" | wc -l)" -ge 1
done
check "the 500-sphere stand-in is swept too" grep -q '^spheres500-textured,' "$csv"
check "PSNRs lie in (0, 99] and fractions in [0, 1]" awk -F, 'NR > 1 && !($8 > 0 && $8 <= 99 && $9 > 0 && $9 <= 99 &&
  $10 >= 0 && $10 <= 1 && $11 >= 0 && $11 <= 1) { bad = 1 } END { exit bad }' "$csv"
check "interior error never exceeds the error over all pixels by much" awk -F, 'NR > 1 && $9 + 0.5 < $8 { bad = 1 } END { exit bad }' "$csv"
check "seen PSNRs lie in (0, 99] and fractions in [0, 1]" awk -F, 'NR > 1 && !($15 > 0 && $15 <= 99 && $16 > 0 && $16 <= 99 &&
  $17 >= 0 && $17 <= 1 && $18 >= 0 && $18 <= 1) { bad = 1 } END { exit bad }' "$csv"
check "20 columns on every row" awk -F, 'NF != 20 { bad = 1 } END { exit bad }' "$csv"
# The msaa axis: 4-sample rows on every scene, with the default shading and texcoords (trilinear
# and anisotropic where an image is read; the untextured grid50 one filter).
check "a 4-sample row for every scene" test "$(awk -F, 'NR > 1 && $19 == 4 { print $1 }' "$csv" | sort -u | wc -l)" -eq "$((scenes + 1))"
check "msaa 1 on every other row" test "$(awk -F, 'NR > 1 && $19 != 1 && $19 != 4' "$csv" | wc -l)" -eq 0
check "grid50: one 4-sample row" test "$(awk -F, '$1 == "grid50" && $19 == 4' "$csv" | wc -l)" -eq 1
# The silhouette-heavy grid of 50 spheres: 4 samples a pixel come nearer the truth over all pixels.
check "grid50: 4 samples beat 1 against the truth over all pixels" awk -F, \
  '$1 == "grid50" && $2 == "phong" && $6 == "auto" && $19 == 1 { one = $15 } $1 == "grid50" && $19 == 4 { four = $15 }
   END { exit !(one > 0 && four > one + 0.5) }' "$csv"
# The truth keeps the edges a one-ray frame stair-steps: on the silhouette-heavy grid of 50
# spheres the seen error over all pixels is far below the geometry error's.
check "grid50: the edges cost more against the truth than against the one-ray reference" awk -F, \
  '$1 == "grid50" && $2 == "phong" && $6 == "auto" && $19 == 1 { found = 1; if (!($15 + 2 < $8)) bad = 1 } END { exit bad || !found }' "$csv"
check "grazing plane: the filter's blur is no geometry error, but the truth sees it" awk -F, \
  '$1 == "grazing-plane" && $2 == "phong" && $3 == "perspective" && $5 == "trilinear" && $6 == "auto" && $19 == 1 { found = 1; if (!($16 + 3 < $9)) bad = 1 } END { exit bad || !found }' "$csv"
# The anisotropic filter is swept on textured scenes, and on the grazing plane the truth sees it
# beat the default trilinear (same shading and coordinates, auto segments).
check "grazing plane: anisotropic rows, nearer the truth than trilinear" awk -F, '
  $1 == "grazing-plane" && $6 == "auto" && $19 == 1 { seen[$2 "/" $3 "/" $5] = $15 }
  END { n = 0; for (k in seen) if (k ~ /anisotropic$/) { t = k; sub(/anisotropic$/, "trilinear", t);
          if (!(t in seen) || !(seen[k] > seen[t] + 1)) bad = 1; ++n }
        exit bad || n == 0 }' "$csv"
check "grid50, reading no image, sweeps one filter" test "$(awk -F, '$1 == "grid50" { print $5 }' "$csv" | sort -u | wc -l)" -eq 1
check "the cost of the ground truth is printed" grep -q "ground truth (4x4 rays a pixel) in" "$out/acc.err"
check "progress and an estimate on stderr" grep -q "left, about" "$out/acc.err"
check "a summary of the defaults per scene" grep -q "phong/perspective/anisotropic16/auto/msaa1" "$out/acc.txt"

"$bin" study accuracy --quick --scene "$out/nope.json" --out "$out/acc2" >/dev/null 2>"$out/err.txt"
check "a missing scene is refused with status 2" test $? -eq 2
check "naming the file" grep -q "nope.json" "$out/err.txt"

# --- the coursework experiment -----------------------------------------------------------------
"$bin" study --out "$out/cw" --counts 2 4 --frames 1 --width 96 --height 54 >"$out/cw.txt" 2>"$out/cw.err"
check "study --out exits 0" test $? -eq 0
cw=$out/cw/coursework.csv
check "coursework.csv: 3 shapes x 2 textures x 2 counts x 2 renderers" test "$(tail -n +2 "$cw" | wc -l)" -eq 24
check "engine and GL at every point" test "$(grep -c ',engine,' "$cw")" -eq 12
for c in coursework_ms_vs_n coursework_spheres_textured coursework_ratio; do
  check "$c.png" is_png "$out/cw/$c.png"
done
check "a fit per series" test "$(grep -c 'fit:' "$out/cw.txt")" -eq 12
check "progress with points left and an estimate" grep -q "of 12 points done, 0 left" "$out/cw.err"

"$bin" study --out "$out/cw2" --no-gl --no-charts --counts 1 --frames 1 --width 32 --height 18 >/dev/null 2>&1
check "study --out --no-gl: the engine alone" test "$(tail -n +2 "$out/cw2/coursework.csv" | wc -l)" -eq 6

# --- the gallery (issue 29, U4): names and the folder checked before anything is made ----------
"$bin" study gallery --case near-cut --case nosuch --out "$out/gal" --width 32 --height 18 --truth-samples 1 >/dev/null 2>"$out/err.txt"
check "gallery --case nosuch: exit 2" test $? -eq 2
check "naming the case and listing the cases" grep -q "no case named nosuch (the cases: affine-grazing, .*near-cut" "$out/err.txt"
check "one line" test "$(wc -l <"$out/err.txt")" -eq 1
check "and no folder made, no case written first" test ! -e "$out/gal"
echo x >"$out/afile"
"$bin" study gallery --case near-cut --out "$out/afile" --width 32 --height 18 --truth-samples 1 >/dev/null 2>"$out/err.txt"
check "gallery --out a file: exit 2 before rendering" test $? -eq 2
check "saying it is not a folder" grep -q "^texview: study gallery: --out $out/afile: is not a folder$" "$out/err.txt"
check "and the file is unchanged" test "$(cat "$out/afile")" = x

echo "$fails failed"
[ "$fails" -eq 0 ]

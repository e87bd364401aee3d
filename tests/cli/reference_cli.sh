#!/usr/bin/env bash
# texview render --reference: the analytic ray caster from the command line (outputs, exit codes).
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$1 src=$2 out=$3/reference
mkdir -p "$out"
png_size() { od -An -tu1 -j16 -N8 "$1" | awk '{print $3*256+$4 "x" $7*256+$8}'; }

rm -f "$out/ref.png"
"$bin" render "$src/assets/scenes/shapes.json" --reference -o "$out/ref.png" --width 96 --height 54 >"$out/stdout.txt"
check "render --reference exits 0 and writes a PNG" test -s "$out/ref.png"
check "render --reference honours the size" test "$(png_size "$out/ref.png")" = "96x54"
check "render --reference says it ray-cast" grep -q "reference ray caster" "$out/stdout.txt"

"$bin" render "$src/assets/scenes/shapes.json" --reference -o "$out/dbg.png" --set render.debug=depth \
  >/dev/null 2>"$out/stderr.txt"
check "a debug view is refused with status 2" test $? -eq 2
check "naming render.debug" grep -q "render.debug" "$out/stderr.txt"

printf '{"objects": [{"shape": "sphere", "texture": {"type": "image", "image": "nope.png"}}]}' >"$out/missing.json"
rm -f "$out/missing.png"
"$bin" render "$out/missing.json" --reference -o "$out/missing.png" --width 32 --height 18 >/dev/null 2>"$out/stderr.txt"
check "a missing texture: status 2" test $? -eq 2
check "naming the field" grep -q "objects\[0\].texture.image" "$out/stderr.txt"
check "and no frame written (SPEC 5: a render that fails writes nothing)" test ! -e "$out/missing.png"
# --samples N: the ground truth, N x N rays a pixel.
"$bin" render "$src/assets/scenes/shapes.json" --reference --samples 3 -o "$out/truth.png" --width 96 --height 54 \
  >"$out/stdout.txt"
check "render --reference --samples 3 exits 0 and writes a PNG" test -s "$out/truth.png"
check "and says how many rays a pixel" grep -q "9 rays a pixel" "$out/stdout.txt"
differs() { ! cmp -s "$1" "$2"; }
check "the truth differs from the one-ray frame (edges are blended)" differs "$out/truth.png" "$out/ref.png"
"$bin" render "$src/assets/scenes/shapes.json" --reference -o "$out/ref2.png" --width 96 --height 54 >/dev/null
check "without --samples the reference is unchanged (byte-identical to the first run)" cmp -s "$out/ref2.png" "$out/ref.png"
for n in 0 -3 65 100000 abc; do
  rm -f "$out/bad.png"
  "$bin" render "$src/assets/scenes/shapes.json" --reference --samples "$n" -o "$out/bad.png" >/dev/null 2>"$out/stderr.txt"
  check "--samples $n: status 2" test $? -eq 2
  check "--samples $n: one line naming --samples" test "$(wc -l <"$out/stderr.txt")" -eq 1 -a "$(grep -c -- --samples "$out/stderr.txt")" -eq 1
  check "--samples $n: no file written" test ! -e "$out/bad.png"
done
"$bin" render "$src/assets/scenes/shapes.json" --samples 4 -o "$out/bad.png" >/dev/null 2>"$out/stderr.txt"
check "--samples without --reference: status 2, naming both" test $? -eq 2 -a "$(grep -c -- "--samples requires --reference" "$out/stderr.txt")" -eq 1

echo "$fails failed"
[ "$fails" -eq 0 ]

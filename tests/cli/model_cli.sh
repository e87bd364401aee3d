#!/usr/bin/env bash
# Models opened directly (issue 28 §1, §2): `texview render MODEL`, `bench MODEL` and `texview
# MODEL` frame any format the loaders take; a file that is neither a scene nor a model, and a
# broken model, exit 2 with one line that names the file.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$1 src=$2 out=$3/model
if [ -z "${DISPLAY:-}" ]; then  # the viewer run below
  exec xvfb-run -a -s "-screen 0 640x480x24" bash "$0" "$@"
fi
require_tools convert
mkdir -p "$out"
models=$src/tests/models
pix() { convert "$1" -format "%[fx:int(255*p{$2,$3}.r+0.5)],%[fx:int(255*p{$2,$3}.g+0.5)],%[fx:int(255*p{$2,$3}.b+0.5)]" info:; }
background="82,87,94"  # the made scene's background, [0.32, 0.34, 0.37]

# Every format renders framed: the frame's centre is the model, its top corner the background.
for m in tetra_ascii.ply box_binary.stl square_ascii.stl quad_tri.off triangle.gltf triangle.glb \
         triangle_zup.dae triangle.3ds triangle_yup.fbx; do
  rm -f "$out/$m.png"
  "$bin" render "$models/$m" -o "$out/$m.png" --width 160 --height 90 >/dev/null 2>"$out/stderr.txt"
  check "$m renders" test -s "$out/$m.png"
  check "$m: nothing on stderr" test ! -s "$out/stderr.txt"
  corner=$(pix "$out/$m.png" 2 2)
  check "$m: the corner is the background (got $corner)" test "$corner" = "$background"
done
# The glTF triangle draws its embedded red, green and blue texture: the frame's mean saturation
# (per mille) is well above the grey box's, whose frame holds only the background's tint.
sat() { convert "$1" -colorspace HSL -channel G -separate -format "%[fx:int(1000*mean)]" info:; }
grey=$(sat "$out/box_binary.stl.png") coloured=$(sat "$out/triangle.glb.png")
check "triangle.glb: the textured model is in frame (saturation $coloured, a grey model's $grey)" test "$coloured" -gt "$((grey + 20))"
# The issue's own example: an OBJ given to render used to be read as JSON ("syntax error").
"$bin" render "$src/assets/models/teapot.obj" -o "$out/teapot.png" --width 160 --height 90 >/dev/null 2>"$out/stderr.txt"
check "an OBJ renders directly" test -s "$out/teapot.png"
# --set reaches the made scene.
"$bin" render "$models/box_binary.stl" -o "$out/red.png" --width 40 --height 30 --set 'render.background=[1,0,0]' >/dev/null
check "--set applies to a model's scene" test "$(pix "$out/red.png" 1 1)" = "255,0,0"
# bench times the same scene.
"$bin" bench "$models/box_binary.stl" --frames 2 --width 64 --height 36 >"$out/bench.txt" 2>&1
check "bench a model: triangles_in counts model and ground ($(cat "$out/bench.txt"))" grep -q '"triangles_in": 14,' "$out/bench.txt"
# The viewer opens a model on the same scene.
rm -f "$out/viewer.png"
(cd "$out" && "$bin" "$models/box_binary.stl" --frames 3 --hide-ui --screenshot viewer.png --width 160 --height 90 >/dev/null 2>viewer.txt)
check "the viewer opens a model" test -s "$out/viewer.png"
check "and frames it: the centre is not the background ($(pix "$out/viewer.png" 80 45))" test "$(pix "$out/viewer.png" 80 45)" != "$background"

# Neither a scene nor a model.
printf '\177ELF not a scene' >"$out/program.bin"
expect_error "a file that is neither: says so" "program.bin: neither a scene file .* nor a model \(.obj .ply" render "$out/program.bin" -o "$out/x.png"
printf 'v 0 0 0\n' >"$out/looks_like.txt"
expect_error "an OBJ under another extension: neither" "looks_like.txt: neither a scene file" bench "$out/looks_like.txt"
# Broken models: one line, the file and what is wrong, before anything is drawn.
printf 'ply\nformat ascii 1.0\nelement vertex 99999\nproperty float x\nend_header\n0\n' >"$out/short.ply"
expect_error "a PLY that counts more than it holds" "short.ply: PLY element vertex counts 99999 records" render "$out/short.ply" -o "$out/x.png"
head -c 500 "$models/box_binary.stl" >"$out/cut.stl"
expect_error "a cut binary STL" "cut.stl: binary STL of 12 facets should be 684 bytes, is 500" render "$out/cut.stl" -o "$out/x.png"
sed 's/"POSITION": 0/"POSITION": 7/' "$models/triangle.gltf" >"$out/bad.gltf"
expect_error "a glTF attribute past the accessors" "bad.gltf: meshes\[0\]\.primitives\[0\]\.attributes\.POSITION" render "$out/bad.gltf" -o "$out/x.png"
: >"$out/empty.glb"
expect_error "an empty GLB" "empty.glb: empty file" render "$out/empty.glb" -o "$out/x.png"
expect_error "a missing model" "nothere.dae" render "$out/nothere.dae" -o "$out/x.png"
rm -f "$out/fifo.ply"; mkfifo "$out/fifo.ply"
expect_error "a FIFO is refused, not opened" "fifo.ply: .*FIFO" render "$out/fifo.ply" -o "$out/x.png"
rm -f "$out/fifo.ply"
expect_error "the viewer refuses a broken model the same way" "cut.stl: binary STL" "$out/cut.stl" --frames 1

exit $fails

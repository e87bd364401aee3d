#!/usr/bin/env bash
# Meshes in the viewer (issue 18 §5), on a private X server:
#   drop quad.obj on the window           it is added as a mesh with its MTL (more triangles in)
#   drop a broken .obj                    the error names the file and line; the scene is unchanged
#   Ctrl+O tet.obj                        the .obj is added, not opened as a scene
#   Ctrl+Shift+S sub/s.json               the mesh files are saved relative to sub/
#   the saved scene renders               with the MTL's red
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$(realpath "$1") src=$(realpath "$2") out=$(realpath -m "$3")/viewer_mesh
if [ -z "${TEXVIEW_PRIVATE_X:-}" ]; then
  TEXVIEW_PRIVATE_X=1 exec xvfb-run -a -s "-screen 0 1280x1024x24 -r" bash "$0" "$@"
fi
require_tools xdotool python3 convert
rm -rf "$out"
mkdir -p "$out/models" "$out/sub"
cd "$out" || exit 1
said() { grep -q -- "$1" "$2"; }
triangles() { frames 2; tail -1 stats.csv | cut -d, -f13; }
drop_files() { python3 "$src/tests/cli/lib/xdnd_drop.py" "$@"; }

printf 'newmtl red\nKd 1 0 0\nKs 0 0 0\n' >models/quad.mtl
# y-up, as the viewer takes an added OBJ (docs/scene-format.md "up"): facing the file's +z, the scene's -y
printf 'mtllib quad.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nusemtl red\nf 1 2 3 4\n' >models/quad.obj
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n' >models/tet.obj
printf 'v 0 0 0\nv 1 0 0\nf 1 2 7\n' >models/broken.obj
cat >s.json <<'JSON'
{"camera": {"position": [0, -6, 0], "target": [0, 0, 0]}, "light": {"intensity": 0, "ambient": [1, 1, 1]},
 "render": {"width": 640, "height": 360}, "objects": [{"shape": "cube", "segments": 1, "position": [0, 30, 0]}]}
JSON

timeout 900 "$bin" s.json --stats stats.csv >stdout.txt 2>stderr.txt &
viewer=$!
wid=$(timeout 30 xdotool search --sync --onlyvisible --name texview | head -1)
check "the viewer window appears" test -n "$wid"
if [ -z "$wid" ]; then kill "$viewer" 2>/dev/null; cat stderr.txt; exit 1; fi
xdotool windowfocus --sync "$wid"
check "frames are being drawn" wait_for 30 rows 4
tri0=$(triangles)

check "quad.obj can be dropped" drop_files "$wid" 320 180 models/quad.obj
check "a dropped .obj is added as a mesh" wait_for 60 said "mesh models/quad.obj: 2 triangles, 1 material(s)" stdout.txt
tri1=$(triangles)
check "and drawn ($tri0 -> $tri1 triangles in)" test "$tri1" -eq $((tri0 + 2))
check "broken.obj can be dropped" drop_files "$wid" 320 180 models/broken.obj
check "a broken .obj names its file and line" wait_for 60 said "broken.obj:3: vertex index 7 out of range (the file has 2) (the scene is unchanged)" stderr.txt
check "and the scene is unchanged" test "$(triangles)" -eq "$tri1"

xdotool key ctrl+o
frames 3
hold ctrl+a
xdotool type --delay 30 models/tet.obj
frames 1
hold Return
check "Ctrl+O adds an .obj as a mesh" wait_for 60 said "mesh models/tet.obj: 4 triangles" stdout.txt
check "it is drawn too" test "$(triangles)" -eq $((tri1 + 4))

xdotool key ctrl+shift+s
frames 3
hold ctrl+a
xdotool type --delay 30 sub/saved.json
frames 1
hold Return
check "Ctrl+Shift+S saves the scene" wait_for 60 said "saved sub/saved.json" stdout.txt
check "with the mesh's file relative to the saved scene" grep -Eq '"file": *"../models/quad.obj"' sub/saved.json
check "and no material of its own (the MTL's applies)" test "$(grep -c '"material"' sub/saved.json)" -eq 1
kill "$viewer" 2>/dev/null
wait "$viewer" 2>/dev/null
"$bin" render sub/saved.json -o saved.png --width 64 --height 36 >/dev/null
check "the saved scene renders" test -s saved.png
# Both boxes are centred 4.95 units ahead, fitted to the primitives' size: about 6.3 pixels a unit
# here. The tetrahedron's would overlap the quad's, so it is moved aside to the left, at the same
# depth (its y-up file is read turned, so its box centre is where the viewer aims it); the quad's
# upper right (0.6, 0.6) is its MTL's red, and the tetrahedron, without an MTL file, the neutral
# light grey (issue 28 §4; it had the primitives' default red, 204,77).
quad=$(convert saved.png -format '%[fx:int(255*p{36,14}.r+0.5)],%[fx:int(255*p{36,14}.g+0.5)]' info:)
check "the quad with its MTL's red (got $quad)" test "$quad" = "255,0"
check "the tetrahedron beside the quad, at its depth (added at x -3.1, y as the quad's)" \
  grep -q 'tet.obj: 4 triangles, 1 material(s), 1 levels, added at (-3.1, -0.0513, -1)' stdout.txt
tet=$(convert saved.png -format '%[fx:int(255*p{16,19}.r+0.5)],%[fx:int(255*p{16,19}.g+0.5)]' info:)
check "the tetrahedron light grey, as a model with no MTL draws (got $tet)" test "$tet" = "204,204"

if [ $fails -ne 0 ]; then
  echo "$fails viewer mesh check(s) failed; viewer stdout and stderr:"; cat stdout.txt stderr.txt; exit 1
fi
echo "all viewer mesh checks passed"

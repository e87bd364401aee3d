#!/usr/bin/env bash
# Meshes from the command line (issue 18): an OBJ with its MTL renders, a bad file exits 2 with
# the file, the line and what is wrong, a missing MTL or texture is a warning.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$1 src=$2 out=$3/mesh
if [ -z "${DISPLAY:-}" ]; then  # bench --gl below
  exec xvfb-run -a -s "-screen 0 640x480x24" bash "$0" "$@"
fi
require_tools convert compare
mkdir -p "$out"

# A quad of two materials: red on the left (x < 0), the library's checker on the right.
cat >"$out/quad.mtl" <<'MTL'
newmtl red
Kd 1 0 0
Ks 0 0 0
newmtl tex
Kd 1 1 1
Ks 0 0 0
map_Kd checker.png
MTL
cat >"$out/quad.obj" <<'OBJ'
mtllib quad.mtl
v -1 -1 0
v 0 -1 0
v 1 -1 0
v -1 1 0
v 0 1 0
v 1 1 0
vt 0 0
vt 0.5 0
vt 1 0
vt 0 1
vt 0.5 1
vt 1 1
g left
usemtl red
f 1/1 2/2 5/5 4/4
g right
usemtl tex
f 2/2 3/3 6/6 5/5
OBJ
pix() { convert "$1" -format "%[fx:int(255*p{$2,$3}.r+0.5)],%[fx:int(255*p{$2,$3}.g+0.5)],%[fx:int(255*p{$2,$3}.b+0.5)]" info:; }
scene() {  # scene FILE OBJ [EXTRA OBJECT FIELDS]
  printf '{"camera": {"position": [0, 0, 3], "up": [0, 1, 0]}, "light": {"intensity": 0, "ambient": [1, 1, 1]},
"render": {"width": 40, "height": 30}, "objects": [{"shape": "mesh", "file": "%s", "up": "z"%s}]}' "$2" "${3:-}" >"$out/$1"
}
scene quad.json quad.obj
rm -f "$out/quad.png"
"$bin" render "$out/quad.json" -o "$out/quad.png" >/dev/null 2>"$out/stderr.txt"
check "a mesh scene renders" test -s "$out/quad.png"
check "and says nothing on stderr" test ! -s "$out/stderr.txt"
left=$(pix "$out/quad.png" 12 15)
check "the left group draws with its MTL Kd (got $left)" test "$left" = "255,0,0"
right=$(pix "$out/quad.png" 28 15)
# the checker's white and (64,128,192) blended by the minified view: blue above red
check "the right group draws its map_Kd, the checker (got $right)" test "${right##*,}" -gt "$((${right%%,*} + 40))"
"$bin" render "$out/quad.json" -o "$out/quad_set.png" --set 'objects[0].material={"color":[0,1,0]}' >/dev/null
left=$(pix "$out/quad_set.png" 12 15)
check "--set material overrides the MTL's (got $left)" test "$left" = "0,255,0"
"$bin" render "$out/quad.json" -o "$out/quad_ref.png" --reference >/dev/null
check "the reference draws the mesh" test "$(pix "$out/quad_ref.png" 12 15)" = "255,0,0"
"$bin" bench "$out/quad.json" --frames 1 --set 'objects[0].segments="full"' >"$out/bench.json"
check "bench counts the mesh's triangles" grep -q '"triangles_in": 4,' "$out/bench.json"

# The GL peer draws the same mesh (glbench_cli.sh's tolerance: 0.5 % of the pixels over 2 %), and
# textures off, which must exceed it, shows the comparison can fail.
"$bin" render "$out/quad.json" -o "$out/quad_cpu.png" --set render.filter=bilinear >/dev/null
"$bin" bench "$out/quad.json" --gl --frames 1 -o "$out/quad_gl.png" --set render.filter=bilinear >/dev/null
over=$(compare -metric AE -fuzz 2% "$out/quad_cpu.png" "$out/quad_gl.png" null: 2>&1)
check "bench --gl draws the mesh's parts as the engine does ($over pixels over)" test "${over%% *}" -le 6
"$bin" bench "$out/quad.json" --gl --frames 1 -o "$out/quad_gl_plain.png" --set render.textures=false >/dev/null
over=$(compare -metric AE -fuzz 2% "$out/quad_cpu.png" "$out/quad_gl_plain.png" null: 2>&1)
check "and an untextured GL frame differs from it ($over pixels over)" test "${over%% *}" -gt 6

# Bad files: exit 2, one line naming the scene, the object, the OBJ file and its line.
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n' >"$out/range.obj"; scene range.json range.obj
expect_error "index out of range" 'range.json: objects\[0\]\.file: .*range.obj:4: vertex index 4 out of range \(the file has 3\)$' render "$out/range.json" -o "$out/x.png"
printf 'v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n' >"$out/nan.obj"; scene nan.json nan.obj
expect_error "NaN coordinate" 'nan.obj:2: vertex coordinate .nan. is not a number$' render "$out/nan.json" -o "$out/x.png"
printf 'v 0 0 0\nv 1 0 0\nf 1 2\n' >"$out/short.obj"; scene short.json short.obj
expect_error "face of two vertices" 'short.obj:3: face has 2 vertices, needs at least 3$' render "$out/short.json" -o "$out/x.png"
: >"$out/empty.obj"; scene empty.json empty.obj
expect_error "empty file" 'empty.obj: empty file$' render "$out/empty.json" -o "$out/x.png"
# An ELF header's first bytes (not the binary under test: in the sanitizer pass that is a script).
printf '\177ELF\002\001\001\000\000\000\000\000\000\000\000\000\003\000\076\000' >"$out/binary.obj"; scene binary.json binary.obj
expect_error "binary file" 'binary.obj:1: binary data' render "$out/binary.json" -o "$out/x.png"
rm -f "$out/fifo.obj"; mkfifo "$out/fifo.obj"; scene fifo.json fifo.obj
expect_error "a FIFO is refused, not read" 'fifo.obj: .*FIFO' render "$out/fifo.json" -o "$out/x.png"
truncate -s 1100M "$out/huge.obj"; scene huge.json huge.obj
expect_error "a file of over 1 GB is refused unread" 'huge.obj' render "$out/huge.json" -o "$out/x.png"
rm -f "$out/huge.obj"
scene gone.json gone.obj
expect_error "a missing model" 'objects\[0\]\.file: gone.obj not found in' render "$out/gone.json" -o "$out/x.png"

# A missing MTL file or texture: a warning, and the frame is written.
sed 's/quad.mtl/nothere.mtl/' "$out/quad.obj" >"$out/nomtl.obj"; scene nomtl.json nomtl.obj
rm -f "$out/nomtl.png"
"$bin" render "$out/nomtl.json" -o "$out/nomtl.png" >/dev/null 2>"$out/stderr.txt"
rc=$?
check "missing MTL: exit 0" test "$rc" -eq 0
check "missing MTL: the frame is written" test -s "$out/nomtl.png"
check "missing MTL: a warning naming the line" grep -q 'warning: .*nomtl.json: objects\[0\]\.file: .*nomtl.obj:1: material library nothere.mtl not found' "$out/stderr.txt"
left=$(pix "$out/nomtl.png" 12 15)
# Issue 28 §4: the neutral light grey (0.8 under the scene's full ambient), not the magenta placeholder
check "missing MTL: its materials draw light grey (got $left)" test "$left" = "204,204,204"
check "missing MTL: one warning for its two undefined materials" grep -q 'nomtl.obj:15: 2 materials are defined in no MTL file read (red, tex); drawing them light grey' "$out/stderr.txt"
sed 's/checker.png/nothere.png/' "$out/quad.mtl" >"$out/notex.mtl"; sed 's/quad.mtl/notex.mtl/' "$out/quad.obj" >"$out/notex.obj"
scene notex.json notex.obj
"$bin" render "$out/notex.json" -o "$out/notex.png" >/dev/null 2>"$out/stderr.txt"
check "missing texture: exit 0 and a warning" grep -q 'material tex: texture nothere.png not found' "$out/stderr.txt"

# Geometry as other tools write it (issues 29 U2, W5; 28 §5): read as the plain file, or refused by line.
printf 'v -3e38 0 0\nv 3e38 0 0\nv 0 3e38 0\nf 1 2 3\n' >"$out/far.obj"; scene far.json far.obj
expect_error "vertices at +-3e38 are refused by line, not drawn as an empty frame" \
  'far.json: objects\[0\]\.file: .*far.obj:1: vertex coordinate -3e38 is beyond \+-1e9, the largest a scene may hold$' \
  render "$out/far.json" -o "$out/x.png"
for form in 'v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r' 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/ 2/ 3/' \
            'v 0 0 0\nv\v1 0 0\nv 0\f1 0\nf 1\f2\v3'; do
  printf "$form\n" >"$out/form.obj"; scene form.json form.obj
  "$bin" render "$out/form.json" -o "$out/form.png" >/dev/null 2>"$out/stderr.txt"
  rc=$?
  check "separators and line ends: '$form' draws its triangle (exit $rc: $(head -c 200 "$out/stderr.txt"))" \
    test "$rc" -eq 0 -a "$(pix "$out/form.png" 21 13)" = "204,204,204"
done

exit $fails

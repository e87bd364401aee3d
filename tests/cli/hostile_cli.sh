#!/usr/bin/env bash
# The command line against hostile input (docs/reliability.md lists every case): deep nesting,
# unsafe output targets, FIFOs, odd texture paths, newlines in names, values that used to pass
# silently, limits, and SIGKILL during render -o. Each gets exit 2 and one line, or a whole file.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$(realpath "$1") src=$(realpath "$2") out=$(realpath -m "$3")/hostile
rm -rf "$out"
mkdir -p "$out"
cd "$out" || exit 1
expect_error() {  # expect_error NAME PATTERN ARGS...: exit 2 and one short stderr line matching PATTERN
  local name=$1 pattern=$2; shift 2
  timeout "${EXPECT_TIMEOUT:-60}" "$bin" "$@" >stdout.txt 2>stderr.txt
  local rc=$? lines chars
  lines=$(wc -l <stderr.txt) chars=$(wc -c <stderr.txt)
  if [ "$rc" -eq 2 ] && [ "$lines" -eq 1 ] && [ "$chars" -lt 400 ] && grep -Eq -- "$pattern" stderr.txt; then
    echo "ok   $name"
  else
    echo "FAIL $name (exit $rc, $lines stderr lines, $chars bytes): $(head -c 300 stderr.txt)"; fails=$((fails + 1))
  fi
}
deep() { python3 -c "print('['*$1 + ']'*$1)"; }
# shapes.json casts shadows; its map at 256 keeps these renders (1280x720 ones among them) about
# as cheap as before: nothing here is about the shadows.
map=(--set render.shadow.resolution=256)
small=(--width 32 --height 18 "${map[@]}")
shapes=$src/assets/scenes/shapes.json

# 1. deep nesting: the error message used to recurse through it and overflow the stack
printf '{"objects": [{"shape": %s}]}' "$(deep 100000)" >deep.json
expect_error "an enum nested 100 000 deep" 'deep.json: line 1, column [0-9]+: nested deeper than 32 levels' render deep.json -o x.png
printf '{"render": {"bump": 1, "shading": %s}}' "$(deep 5000)" >deep2.json
expect_error "render.shading nested 5 000 deep" 'nested deeper than 32 levels' render deep2.json -o x.png
expect_error "a --set value nested 50 000 deep" '^texview: --set render\.shading=\[\[\[.*\.\.\.: value: line 1, column [0-9]+: nested deeper' \
  render "$shapes" -o x.png --set "render.shading=$(deep 50000)"
printf '{"keyframes": %s}' "$(deep 100000)" >deep_path.json
expect_error "a camera path nested 100 000 deep" 'deep_path.json: line 1, column 46: nested deeper' bench "$shapes" --path deep_path.json --frames 1

# 2. output targets
expect_error "-o /dev/full fails with the reason" 'cannot write /dev/full: No space left on device' render "$shapes" -o /dev/full "${small[@]}"
check "/dev/full is still a device" test -c /dev/full
"$bin" render "$shapes" -o - "${small[@]}" >stdout.png 2>stderr.txt
check "-o - writes the PNG to standard output" test "$(head -c 4 stdout.png | od -An -c | tr -d ' ')" = '211PNG'
check "-o - reports on stderr, not into the PNG" grep -q "wrote standard output" stderr.txt
echo precious >victim.txt
ln -s victim.txt planted.png.tmp
"$bin" render "$shapes" -o planted.png "${small[@]}" >/dev/null 2>&1
check "a planted OUT.tmp link is not followed" test "$(cat victim.txt)" = precious
check "and the render lands whole" test -s planted.png
mkdir folder.png
expect_error "-o a folder is refused" 'cannot write folder.png: is a folder' render "$shapes" -o folder.png "${small[@]}"
expect_error "-o into a missing folder" 'no/such/x.png: No such file or directory' render "$shapes" -o no/such/x.png "${small[@]}"
# Two renders to one path at once: both succeed and the file is one of them, whole.
"$bin" render "$shapes" -o ref_small.png --width 64 --height 36 "${map[@]}" >/dev/null
"$bin" render "$shapes" -o ref_large.png --width 1280 --height 720 "${map[@]}" >/dev/null
for round in 1 2 3; do
  "$bin" render "$shapes" -o race.png --width 64 --height 36 "${map[@]}" >/dev/null 2>race_a.txt & a=$!
  "$bin" render "$shapes" -o race.png --width 1280 --height 720 "${map[@]}" >/dev/null 2>race_b.txt & b=$!
  wait $a; rc_a=$?; wait $b; rc_b=$?
  check "concurrent renders $round: both exit 0" test $rc_a -eq 0 -a $rc_b -eq 0
  check "concurrent renders $round: the file is one of them, whole" bash -c 'cmp -s race.png ref_small.png || cmp -s race.png ref_large.png'
done
check "no temporary file is left behind" test -z "$(ls -A | grep '^\.race\.png\.')"

# 3. non-regular inputs never hang
mkfifo fifo.json
expect_error "a FIFO as the scene is refused at once" 'fifo.json: is a FIFO' render fifo.json -o x.png
expect_error "a FIFO as the camera path" 'fifo.json: is a FIFO' bench "$shapes" --path fifo.json --frames 1
expect_error "a folder as the scene" 'texview: \.: is a folder' render . -o x.png
mkdir tex_dir.png
ln -s loop_b.png loop_a.png
ln -s loop_a.png loop_b.png
printf '{"render": {"width": 8, "height": 8}, "objects": [{"shape": "cube", "texture": {"image": "tex_dir.png"}}]}' >tex_dir.json
expect_error "a texture that is a folder says so" 'objects\[0\]\.texture\.image: texture tex_dir.png: .*tex_dir.png: is a folder' render tex_dir.json -o x.png
printf '{"render": {"width": 8, "height": 8}, "objects": [{"shape": "cube", "texture": {"image": "loop_a.png"}}]}' >tex_loop.json
expect_error "a texture that is a link loop says so" 'texture loop_a.png: .*loop_a.png: is a symbolic link loop' render tex_loop.json -o x.png

# 4. messages: file names and keys with newlines stay one line; nlohmann's exception text never shows
printf '{"camra": 1}' >"$(printf 'new\nline.json')"
expect_error "a file name with a newline is escaped" 'new\\nline.json: camra: unknown key' render "$(printf 'new\nline.json')" -o x.png
printf '{"cam\\nera": 1}' >key_newline.json
expect_error "a key with a newline is escaped" 'key_newline.json: cam\\nera: unknown key' render key_newline.json -o x.png
printf '{"keyframes": [{"time": 1e400, "position": [0,-1,0], "target": [0,0,0]}]}' >big_path.json
expect_error "a camera path with 1e400 names the file" 'big_path.json: .*1e400' bench "$shapes" --path big_path.json --frames 1
check "and shows no exception text" bash -c '! grep -q "json.exception" stderr.txt'
expect_error "--set with bytes that are not UTF-8" '^texview: --set argument is not valid UTF-8 \(byte 17\)$' render "$shapes" -o x.png --set "$(printf 'objects[0].name=\xff')"

# 5. bad input that used to pass silently
printf '{"render": {"width": 16, "height": 16}, "objects": [{"shape": "cube", "position": [0, -80, 0], "texture": {"image": "nope.png"}}]}' >offscreen.json
expect_error "a missing texture on an off-screen object" 'objects\[0\]\.texture\.image: texture nope.png' render offscreen.json -o x.png
expect_error "camera.near 1e-7" 'camera\.near: must be at least far / 100000' render "$shapes" -o x.png --set camera.near=1e-7
expect_error "a camera at 3e38" 'camera\.position\[0\]: must be in \[-1e\+09,1e\+09\], got 3e\+38' render "$shapes" -o x.png --set 'camera.position=[3e38,0,0]'
expect_error "a camera 1e30 away" 'camera\.position\[1\]: must be in' render "$shapes" -o x.png --set 'camera.position=[0,-1e30,0]'
expect_error "a procedural frequency of 1e9" 'texture\.frequency: must be at most 10000, got 1e\+09' render "$shapes" -o x.png \
  --set 'objects[0].texture={"function": "marble", "frequency": 1e9}'
printf '{"render": {"width": 16, "width": 32}}' >dup.json
expect_error "a duplicate key" 'dup.json: render\.width: duplicate key \(line 1, column 26\)' render dup.json -o x.png

# 6. limits that hold together
rm -f cube.png
expect_error "segments past the cube's cap" 'segments: must be in \[1,1024\] for a cube, got 1025' render "$shapes" -o cube.png \
  --set 'objects[0]={"shape": "cube", "segments": 1025}'
check "and no PNG is written" test ! -e cube.png
python3 -c "import json; print(json.dumps({'objects': [{'shape': 'sphere'}] * 100000}))" >many.json
expect_error "100 000 spheres exceed the frame budget" 'many.json: objects: the scene holds 102400000 triangles, over the 16777216' render many.json -o x.png

# 7. SIGKILL during render -o: the output is always the old PNG or the new one, whole.
"$bin" render "$shapes" -o new_ref.png --width 1600 --height 900 >/dev/null
cp ref_small.png target.png
kills=0 landed=0
for round in $(seq 1 15); do
  "$bin" render "$shapes" -o target.png --width 1600 --height 900 >/dev/null 2>&1 & pid=$!
  sleep "0.$((RANDOM % 10))$((RANDOM % 10))"
  kill -KILL $pid 2>/dev/null && kills=$((kills + 1))
  wait $pid 2>/dev/null
  cmp -s target.png new_ref.png && landed=$((landed + 1))
  if ! cmp -s target.png ref_small.png && ! cmp -s target.png new_ref.png; then
    echo "FAIL render -o killed in round $round left a partial or mixed PNG"; fails=$((fails + 1))
  fi
  cp ref_small.png target.png
  rm -f .target.png.*
done
echo "     render -o: $kills of 15 runs killed while running; $landed left the new PNG, the rest the old one, none a partial"

# 8. the third round (issue 21): F1-F16 of docs/reliability.md
# F1: a render that fails writes nothing; the old file stays byte for byte.
"$bin" render "$shapes" -o keep.png "${small[@]}" >/dev/null
cp keep.png keep_ref.png
printf '{"camera":{"position":[1.2,-7.2,3.2],"target":[0,0.4,-0.1]},"objects":[{"shape":"cube","texture":{"image":"missing.png"}}]}' >missing_tex.json
head -c 200 "$src/assets/textures/checker.png" >trunc.png
python3 - <<'PY'
import struct, zlib
def chunk(t, d): return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
open('huge.png', 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', 100000, 100000, 8, 6, 0, 0, 0))
                             + chunk(b'IDAT', zlib.compress(b'')) + chunk(b'IEND', b''))
PY
for t in trunc huge; do printf '{"objects":[{"shape":"cube","texture":{"image":"%s.png"}}]}' $t >$t.json; done
f1_case() {  # f1_case NAME PATTERN ARGS...: refused, nothing claimed, keep.png untouched
  local name=$1; shift
  expect_error "F1 $name: exit 2" "$@"
  check "F1 $name: no 'wrote' line" test ! -s stdout.txt
  check "F1 $name: the old file stays byte for byte" cmp -s keep.png keep_ref.png
}
f1_case "a missing texture" 'missing_tex.json: objects\[0\]\.texture\.image: texture missing.png' render missing_tex.json -o keep.png "${small[@]}"
f1_case "a missing texture, --reference" 'missing_tex.json: objects\[0\]\.texture\.image: texture missing.png' \
  render missing_tex.json -o keep.png "${small[@]}" --reference
f1_case "a truncated texture" 'trunc.json: .*trunc.png: corrupt or truncated' render trunc.json -o keep.png "${small[@]}"
f1_case "a folder as the texture" 'tex_dir.png: is a folder' render tex_dir.json -o keep.png "${small[@]}"
f1_case "a 100000x100000 size claim" 'huge.png: 100000x100000 is over the 16384-pixel limit' render huge.json -o keep.png "${small[@]}"
f1_case "a 100000x100000 size claim, --reference" 'huge.png: 100000x100000' render huge.json -o keep.png "${small[@]}" --reference
rm -f nothing.png
expect_error "F1 a failed render to a new name" 'texture missing.png' render missing_tex.json -o nothing.png "${small[@]}"
check "F1 and no file appears" test ! -e nothing.png

# F2: the viewer's --frames 0 is refused before any window opens (0 used to mean "no limit").
expect_error "F2 viewer --frames 0" '^texview: --frames: must be an integer in \[1,2147483647\], got 0' "$shapes" --frames 0

# F3: an up vector whose float length under- or overflows draws as its direction does.
"$bin" render "$shapes" -o up_empty.png "${small[@]}" --set 'objects=[]' >/dev/null
for up in '[1e-30,0,1e-30]' '[1e20,0,1e20]' '[3e38,3e38,3e38]'; do
  for mode in raster reference; do
    extra=(); [ $mode = reference ] && extra=(--reference)
    rm -f up.png
    "$bin" render "$shapes" -o up.png "${small[@]}" --set "camera.up=$up" "${extra[@]}" >/dev/null 2>&1
    check "F3 camera.up=$up ($mode): exit 0, a frame that is not empty" bash -c 'test -s up.png && ! cmp -s up.png up_empty.png'
  done
done
"$bin" render "$shapes" -o up_tiny.png "${small[@]}" --set 'camera.up=[1e-30,0,1e-30]' >/dev/null
"$bin" render "$shapes" -o up_unit.png "${small[@]}" --set 'camera.up=[1,0,1]' >/dev/null
check "F3 [1e-30,0,1e-30] draws exactly as [1,0,1]" cmp -s up_tiny.png up_unit.png

# F5: a write-protected target is refused, as cp refuses it (mode bits checked, so also as root).
echo precious >ro.png
chmod 0400 ro.png
expect_error "F5 -o a mode-0400 file" '^texview: cannot write ro.png: is write-protected \(mode 0400\)' render "$shapes" -o ro.png "${small[@]}"
check "F5 and it is unchanged" test "$(cat ro.png)" = precious
# As a user that is not root, where the bits alone decide (setpriv: no account needed).
if [ "$(id -u)" -eq 0 ] && command -v setpriv >/dev/null && setpriv --reuid=65534 --regid=65534 --clear-groups true 2>/dev/null; then
  mkdir -m 0777 nonroot
  echo precious >nonroot/ro.png
  chown 65534:65534 nonroot/ro.png
  chmod 0400 nonroot/ro.png
  as_nobody() { setpriv --reuid=65534 --regid=65534 --clear-groups "$@"; }
  as_nobody "$bin" render "$shapes" -o nonroot/ro.png "${small[@]}" >stdout.txt 2>stderr.txt
  check "F5 as uid 65534: -o its own mode-0400 file exits 2" test $? -eq 2
  check "F5 as uid 65534: the message says write-protected" grep -q 'nonroot/ro.png: is write-protected (mode 0400)' stderr.txt
  check "F5 as uid 65534: the file is unchanged" test "$(cat nonroot/ro.png)" = precious
  # F15: gen-textures into a folder it may not create gives the real cause.
  mkdir -m 0755 locked
  as_nobody "$bin" gen-textures locked/lib >stdout.txt 2>stderr.txt
  rc=$?
  check "F15 gen-textures under a folder it cannot write: exit 2, Permission denied, one line" \
    bash -c "test $rc -eq 2 && test \$(wc -l <stderr.txt) -eq 1 && grep -q 'cannot create folder locked/lib: Permission denied' stderr.txt"
else
  echo "skip F5/F15 as a non-root user: not running as root with setpriv, so no other uid can be taken"
fi

# F6: an output that is one of the inputs is refused (compared by device and inode).
cp "$shapes" own.json
cp own.json own_ref.json
expect_error "F6 -o the scene itself" '^texview: cannot write own.json: it is the scene file' render own.json -o own.json "${small[@]}"
check "F6 and the scene is unchanged" cmp -s own.json own_ref.json
ln -s own.json own_link.png
expect_error "F6 -o a link to the scene" 'cannot write own_link.png: it is the scene file' render own.json -o own_link.png "${small[@]}"
ln own.json own_hard.png
expect_error "F6 -o a hard link to the scene" 'cannot write own_hard.png: it is the scene file' render own.json -o own_hard.png "${small[@]}"
check "F6 and the scene is still unchanged" cmp -s own.json own_ref.json
cp "$src/assets/textures/checker.png" own_tex.png
cp own_tex.png own_tex_ref.png
printf '{"render": {"width": 8, "height": 8}, "objects": [{"shape": "cube", "texture": {"image": "own_tex.png"}}]}' >own_tex.json
expect_error "F6 -o the scene's texture" 'cannot write own_tex.png: it is objects\[0\]\.texture\.image' render own_tex.json -o own_tex.png
expect_error "F6 -o the texture, --reference" 'it is objects\[0\]\.texture\.image' render own_tex.json -o own_tex.png --reference
check "F6 and the texture is unchanged" cmp -s own_tex.png own_tex_ref.png
printf '{"keyframes": [{"time": 0, "position": [0,-10,2], "target": [0,0,0]}]}' >own_path.json
cp own_path.json own_path_ref.json
expect_error "F6 viewer --screenshot the --play path" 'cannot write own_path.json: it is the --play camera path' \
  "$shapes" --play own_path.json --screenshot own_path.json --frames 1
expect_error "F6 viewer --stats the scene" 'cannot write own.json: it is the scene file' own.json --stats own.json --frames 1
check "F6 and the path is unchanged" cmp -s own_path.json own_path_ref.json

# F8: the same path for two outputs is refused.
expect_error "F8 --stats and --screenshot the same file" '^texview: --stats and --screenshot name the same file \(same.out\)' \
  "$shapes" --stats same.out --screenshot same.out --frames 1
expect_error "F8 the same file by two spellings" '\-\-stats and --screenshot name the same file' \
  "$shapes" --stats ./same.out --screenshot same.out --frames 1

# F9, F10: a scene that is not an object is refused as such, with or without --set.
echo null >null.json
echo '[]' >array.json
echo 42 >number.json
expect_error "F9 a null scene with --set" '^texview: null.json: must be an object, got null$' render null.json -o x.png --set render.width=64
expect_error "F10 an array scene with --set" '^texview: array.json: must be an object, got array$' render array.json -o x.png --set render.width=64
expect_error "F10 a number scene with --set" '^texview: number.json: must be an object, got number$' render number.json -o x.png --set render.width=64

# F11: integers past int report the field's own range and the number in its shortest form.
expect_error "F11 width 4294967297" 'render\.width: must be an integer in \[1,16384\], got 4294967297$' render "$shapes" -o x.png --set render.width=4294967297
expect_error "F11 width 1e10" 'render\.width: must be an integer in \[1,16384\], got 1e\+10$' render "$shapes" -o x.png --set render.width=1e10
expect_error "F11 width 99999999999999999999999" 'render\.width: must be an integer in \[1,16384\], got 1e\+23$' \
  render "$shapes" -o x.png --set render.width=99999999999999999999999
printf '{"render": {"span": 4294967297}}' >span.json
expect_error "F11 span 4294967297 in a file" 'span.json: render\.span: must be an integer in \[1,2147483647\], got 4294967297$' render span.json -o x.png
printf '{"objects": [{"shape": "cube", "segments": 1e12}]}' >seg.json
expect_error "F11 segments 1e12" 'objects\[0\]\.segments: must be in \[1,1024\] for a cube, got 1e\+12$' render seg.json -o x.png

# F12: command-line numbers: a short range message, "not a number" for words.
expect_error "F12 bench --threads -1" '^texview: --threads: must be an integer in \[0,64\], got -1 \(run texview --help\)$' bench "$shapes" --threads -1
expect_error "F12 bench --frames abc" '^texview: --frames: not a number: abc \(run texview --help\)$' bench "$shapes" --frames abc
expect_error "F12 bench --threads abc" '^texview: --threads: not a number: abc' bench "$shapes" --threads abc
expect_error "F12 render --width 1.5" '^texview: --width: must be an integer in \[1,16384\], got 1.5' render "$shapes" -o x.png --width 1.5
expect_error "F12 study --threads -3" '^texview: --threads: must be an integer in \[0,64\], got -3' study --threads -3

# F13: an index into a missing array says so.
echo '{}' >empty.json
expect_error "F13 objects[0] of an empty scene" "^texview: --set objects\[0\]\.shape=cube: objects\[0\]: index past the end \(objects has 0\)$" \
  render empty.json -o x.png --set 'objects[0].shape=cube'

# F14: a --set value that is broken JSON is not taken as a string.
expect_error "F14 --set 1e400" '^texview: --set camera\.fov_y_deg=1e400: value: 1e400 overflows a double$' render "$shapes" -o x.png --set camera.fov_y_deg=1e400
expect_error "F14 --set NaN" '^texview: --set camera\.fov_y_deg=NaN: value: NaN is not a JSON number' render "$shapes" -o x.png --set camera.fov_y_deg=NaN
expect_error "F14 --set Infinity" 'value: Infinity is not a JSON number' render "$shapes" -o x.png --set camera.fov_y_deg=Infinity
expect_error "F14 --set [0,-20," '^texview: --set camera\.position=\[0,-20,: value: not valid JSON \(line 1, column 8: ' \
  render "$shapes" -o x.png --set 'camera.position=[0,-20,'
"$bin" render "$shapes" -o bare.png "${small[@]}" --set render.shading=phong --set 'objects[0].name=2k cube' >/dev/null 2>stderr.txt
check "F14 a bare word is still a string" test $? -eq 0

# F16: the rest, each refused or reported.
expect_error "F16a bench --threads 100000" '^texview: --threads: must be an integer in \[0,64\], got 100000' bench "$shapes" --threads 100000
expect_error "F16a render.threads 100000" 'render\.threads: must be an integer in \[0,64\], got 100000$' render "$shapes" -o x.png --set render.threads=100000
expect_error "F16c render.max_anisotropy 0" 'render\.max_anisotropy: must be an integer in \[1,64\], got 0$' render "$shapes" -o x.png --set render.max_anisotropy=0
expect_error "F16b bench --gl --threads 100000" '^texview: --threads: must be an integer in \[0,64\]' bench "$shapes" --gl --threads 100000
printf '{"objects": [{"shape": "cube", "texture": {"image": "checker.png\\u0000evil"}}]}' >nul_name.json
expect_error "F16c an image name with a NUL" 'objects\[0\]\.texture\.image: must not contain a NUL character, got "checker.png\\x00evil"$' render nul_name.json -o x.png
mkdir -p gen_empty && (cd gen_empty && timeout 60 "$bin" gen-textures '' >../stdout.txt 2>../stderr.txt; echo $? >../rc.txt)
check "F16d gen-textures '': exit 2 with one line" bash -c 'test "$(cat rc.txt)" -eq 2 && grep -q "gen-textures: the folder name is empty" stderr.txt'
check "F16d and nothing is written into the current folder" test -z "$(ls -A gen_empty)"
expect_error "F16e -o pic.jpg" '^texview: cannot write pic.jpg: render writes PNG only \(name it \.png\)$' render "$shapes" -o pic.jpg "${small[@]}"
check "F16e and no pic.jpg" test ! -e pic.jpg
expect_error "F16e --screenshot shot.jpg" 'cannot write shot.jpg: the viewer writes PNG only' "$shapes" --screenshot shot.jpg --frames 1
expect_error "F16f study --csv nodir/x.csv" '^texview: cannot write nodir/x.csv: No such file or directory$' study --csv nodir/x.csv --frames 1 --counts 1

# --- round 4 (issue 29): export -----------------------------------------------------------------
printf '{"keyframes": [{"time": 0, "position": [0,-10,4], "target": [0,0,0]}, {"time": 1, "position": [6,-8,4], "target": [0,0,0]}]}' >r4_path.json
r4=(--path r4_path.json --fps 4 "${small[@]}")
# H4: a FIFO at a frame's name blocked the write (or --resume's read) until a signal.
mkdir -p r4_fifo && mkfifo r4_fifo/2.png
EXPECT_TIMEOUT=20 expect_error "H4 a FIFO at a frame's name" '^texview: cannot write r4_fifo/2.png \(frame 2 of r4_fifo/%d.png\): is a FIFO$' \
  render "$shapes" "${r4[@]}" -o 'r4_fifo/%d.png'
EXPECT_TIMEOUT=20 expect_error "H4 a FIFO at a frame's name, --resume" 'r4_fifo/2.png \(frame 2 of r4_fifo/%d.png\): is a FIFO$' \
  render "$shapes" "${r4[@]}" -o 'r4_fifo/%d.png' --resume
check "H4 and nothing was written" test -p r4_fifo/2.png -a ! -e r4_fifo/0.png
# D1: a frame's name that is one of the inputs (the texture, the path file, the scene).
mkdir -p r4_tex r4_pathfile r4_scene
cp "$src/assets/textures/checker.png" r4_tex/0.png
printf '{"objects": [{"shape": "cube", "texture": {"image": "0.png"}}]}' >r4_tex/scene.json
expect_error "D1 -o %d.png over the scene's texture 0.png" '^texview: cannot write r4_tex/0.png \(frame 0 of r4_tex/%d.png\): it is objects\[0\]\.texture\.image$' \
  render r4_tex/scene.json "${r4[@]}" -o 'r4_tex/%d.png'
check "D1 and the texture is unchanged" cmp -s r4_tex/0.png "$src/assets/textures/checker.png"
cp r4_path.json r4_pathfile/1.png
expect_error "D1 a path file named like a frame" 'cannot write r4_pathfile/1.png \(frame 1 of r4_pathfile/%d.png\): it is the --path camera path$' \
  render "$shapes" --path r4_pathfile/1.png --fps 4 "${small[@]}" -o 'r4_pathfile/%d.png'
check "D1 and the path file is unchanged" cmp -s r4_pathfile/1.png r4_path.json
cp "$shapes" r4_scene/3.png
ln -s 3.png r4_scene/1.png
expect_error "D1 a scene named like a frame, reached through a link" 'cannot write r4_scene/[13].png \(frame [13] of r4_scene/%d.png\): it is the scene file$' \
  render r4_scene/3.png "${r4[@]}" -o 'r4_scene/%d.png'
check "D1 and the scene is unchanged" cmp -s r4_scene/3.png "$shapes"
# D3: a video onto a write-protected file is refused; onto a link, the link's target replaced.
"$bin" render "$shapes" "${r4[@]}" -o r4_video.mp4 >/dev/null 2>&1
cp r4_video.mp4 r4_ro.mp4 && chmod 400 r4_ro.mp4
expect_error "D3 a video onto a mode-0400 file" '^texview: cannot write r4_ro.mp4: is write-protected \(mode 0400\)$' render "$shapes" "${r4[@]}" -o r4_ro.mp4
check "D3 and the 0400 file is unchanged, mode and bytes" bash -c 'test "$(stat -c %a r4_ro.mp4)" = 400 && cmp -s r4_ro.mp4 r4_video.mp4'
echo old >r4_target.mp4 && ln -s r4_target.mp4 r4_link.mp4
"$bin" render "$shapes" "${r4[@]}" -o r4_link.mp4 >/dev/null 2>&1
check "D3 a video onto a symlink: exit 0" test $? -eq 0
check "D3 the link is kept and its target replaced" bash -c 'test -L r4_link.mp4 && test "$(readlink r4_link.mp4)" = r4_target.mp4 && test "$(head -c 8 r4_target.mp4 | tail -c 4)" = ftyp'
check "D3 and no partial file is left" test -z "$(ls -A | grep partial)"
# W3: -o naming a folder: refused before rendering, nothing left in it or beside it.
mkdir -p r4_out/x.mp4
expect_error "W3 -o out/x.mp4 where that is a folder" '^texview: cannot write r4_out/x.mp4: is a folder$' render "$shapes" "${r4[@]}" -o r4_out/x.mp4
check "W3 and nothing is left" bash -c 'test "$(ls -A r4_out)" = x.mp4 && test -z "$(ls -A r4_out/x.mp4)"'
# U5: --fps as given, and an empty --fps.
expect_error "U5 --fps 1000.0001 is shown as given" 'must be in \[0.001, 1000\], got 1000.0001$' render "$shapes" --path r4_path.json --fps 1000.0001 -o r4_u5.mp4
expect_error "U5 --fps ''" "^texview: --fps: not a number: '' \(run texview --help\)$" render "$shapes" --path r4_path.json --fps '' -o r4_u5.mp4
# U6: a video name with a newline is escaped in every line; extensions are case-blind.
"$bin" render "$shapes" "${r4[@]}" -o $'r4_new\nline.mp4' >stdout.txt 2>stderr.txt
check "U6 a video name with a newline: one line on stdout, escaped" bash -c 'test "$(wc -l <stdout.txt)" -eq 1 && grep -q "^wrote r4_new\\\\nline.mp4 (4 frames" stdout.txt'
check "U6 and on stderr" bash -c '! grep -qx "line.mp4.*" stderr.txt && grep -q "r4_new\\\\nline.mp4: " stderr.txt'
"$bin" render "$shapes" "${r4[@]}" -o r4_upper.MP4 >/dev/null 2>&1
check "U6 -o x.MP4 is an MP4" bash -c 'test "$(head -c 8 r4_upper.MP4 | tail -c 4)" = ftyp'
"$bin" render "$shapes" "${r4[@]}" -o r4_upper.MKV >/dev/null 2>&1
check "U6 -o x.MKV is Matroska" test "$(od -An -tx1 -N4 r4_upper.MKV | tr -d ' ')" = 1a45dfa3
"$bin" render "$shapes" "${r4[@]}" -o 'r4_upper/F%d.PNG' >/dev/null 2>&1
check "U6 -o F%d.PNG is a sequence" test -s r4_upper/F3.PNG

# Round 4 (issue 29): a model's MTL files and textures are inputs as the scene's own are.
mkdir -p mtl4
mesh_scene() {  # mesh_scene SCENE OBJ: a scene of the one mesh
  printf '{"render": {"width": 32, "height": 18}, "objects": [{"shape": "mesh", "file": "%s"}]}' "$2" >"mtl4/$1"
}
tri_obj() {  # tri_obj OBJ MTLLIB: a textured triangle using material m
  printf 'mtllib %s\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl m\nf 1/1 2/2 3/3\n' "$2" >"mtl4/$1"
}
rm -f mtl4/fifo.mtl; mkfifo mtl4/fifo.mtl; tri_obj fifo.obj fifo.mtl; mesh_scene fifo.json fifo.obj
expect_error "H1 mtllib naming a FIFO" 'fifo.json: objects\[0\]\.file: .*fifo.obj:1: material library fifo.mtl: .*fifo.mtl: is a FIFO$' render mtl4/fifo.json -o x.png
expect_error "H1 and bench" 'fifo.obj:1: material library fifo.mtl: .*is a FIFO$' bench mtl4/fifo.json --frames 1
ln -sf /dev/zero mtl4/zero.mtl; tri_obj zero.obj zero.mtl; mesh_scene zero.json zero.obj
expect_error "H2 mtllib a link to /dev/zero" 'zero.obj:1: material library zero.mtl: .*zero.mtl: is a character device$' render mtl4/zero.json -o x.png
ln -sf /dev/urandom mtl4/random.mtl; tri_obj random.obj random.mtl; mesh_scene random.json random.obj
expect_error "H2 mtllib a link to /dev/urandom" 'random.obj:1: material library random.mtl: .*is a character device$' render mtl4/random.json -o x.png
truncate -s 1G mtl4/big.mtl; tri_obj big.obj big.mtl; mesh_scene big.json big.obj
expect_error "H2 a 1 GiB MTL is refused unread" 'big.obj:1: material library big.mtl: .*big.mtl: too large \(1073741824 bytes, at most 67108864\)$' render mtl4/big.json -o x.png
rm -f mtl4/big.mtl
cp "$src/assets/textures/bricks.png" mtl4/bricks.png
printf 'newmtl m\nKd 1 1 1\nmap_Kd bricks.png\n' >mtl4/bricks.mtl; tri_obj bricks.obj bricks.mtl; mesh_scene bricks.json bricks.obj
sum=$(cksum <mtl4/bricks.png)
expect_error "D2 -o the MTL's map_Kd" "cannot write mtl4/bricks.png: it is objects\[0\]\.file's texture \(map_Kd of material m\)$" render mtl4/bricks.json -o mtl4/bricks.png
check "D2 and the texture is unchanged" test "$(cksum <mtl4/bricks.png)" = "$sum"
expect_error "D2 -o the MTL file" "cannot write mtl4/bricks.mtl: it is objects\[0\]\.file's material library$" render mtl4/bricks.json -o mtl4/bricks.mtl
check "D2 and the MTL is unchanged" grep -q '^map_Kd bricks.png$' mtl4/bricks.mtl
printf 'not a png' >mtl4/bad.png
printf 'newmtl m\nKd 1 1 1\nmap_Kd bad.png\n' >mtl4/bad.mtl; tri_obj bad.obj bad.mtl; mesh_scene bad.json bad.obj
expect_error "U1 a bad map_Kd names the OBJ, the MTL and its line" 'bad.json: objects\[0\]\.file: .*mtl4/bad.obj: .*mtl4/bad.mtl:3: map_Kd bad.png: texture .*bad.png: ' render mtl4/bad.json -o x.png
check "U1 not the scene's texture field, which it lacks" bash -c '! grep -q "texture.image" stderr.txt'
python3 -c "
print('v 0 0 0\nv 1 0 0\nv 0 1 0')
for i in range(1000): print('usemtl m%d\nf 1 2 3' % i)" >mtl4/undefined.obj
mesh_scene undefined.json undefined.obj
timeout 60 "$bin" render mtl4/undefined.json -o undefined.png >/dev/null 2>stderr.txt
# 1 000 here: a frame of 5 000 parts took 31 s under ASan on a busy machine; model_test loads 5 000.
check "U6 1 000 undefined materials: exit 0" test $? -eq 0
check "U6 and one warning line that counts them" bash -c '[ "$(wc -l <stderr.txt)" -eq 1 ] && grep -q "1000 materials are defined in no MTL file read (m0, m1, m2 and 997 more); drawing them light grey" stderr.txt'

if [ $fails -ne 0 ]; then echo "$fails hostile command-line check(s) failed"; exit 1; fi
echo "all hostile command-line checks passed"

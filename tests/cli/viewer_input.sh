#!/usr/bin/env bash
# Real input events into the viewer window (xdotool through the X server's XTEST extension):
# F12, hold W to fly forward, T to switch textures off, F12 again, then a mouse look, holding K,
# Home, a click that selects the sphere and Delete, and Ctrl+Q answered with D (discard) in the
# unsaved-changes prompt.
# Asserts, from --stats and the screenshots:
#   - the camera moved forward along its view direction while W was held, turned right on the
#     look and on K, and went back to the scene's camera on Home;
#   - the first F12 frame equals `texview render` of the scene (textured, start camera);
#   - the second equals `texview render --set render.textures=false` at the moved camera, and
#     differs clearly from the textured render at that camera;
#   - the click selected the sphere and Delete removed it (fewer triangles in);
#   - the viewer exits 0.
# It runs on its own private X server so no other window can take the keyboard focus.
set -u
bin=$(realpath "$1") src=$(realpath "$2") out=$3/viewer_input
if [ -z "${TEXVIEW_PRIVATE_X:-}" ]; then
  TEXVIEW_PRIVATE_X=1 exec xvfb-run -a -s "-screen 0 1280x1024x24" bash "$0" "$@"
fi
command -v xdotool >/dev/null || { echo "FAIL: xdotool is not installed"; exit 1; }
rm -rf "$out"
mkdir -p "$out"
cd "$out" || exit 1
fails=0
check() {  # check NAME CONDITION...
  local name=$1; shift
  if "$@"; then echo "ok   $name"; else echo "FAIL $name"; fails=$((fails + 1)); fi
}
differing() {
  local n
  n=$(compare -metric AE -fuzz 1% "$1" "$2" null: 2>&1)
  if [[ "$n" =~ ^[0-9]+$ ]]; then echo "$n"; else echo 999999999; fi
}
le() { [ "$1" -le "$2" ]; }
ge() { [ "$1" -ge "$2" ]; }
# wait_for SECONDS COMMAND...: poll until the command succeeds
wait_for() {
  local limit=$1; shift
  local i
  for ((i = 0; i < limit * 10; i++)); do "$@" && return 0; sleep 0.1; done
  return 1
}
rows() { [ "$(wc -l <stats.csv)" -ge "$1" ]; }
shots() { [ "$(grep -c 'screenshot saved to' stdout.txt)" -ge "$1" ]; }
W=960 H=540

cat >scene.json <<'JSON'
{
  "camera": {"position": [0, -6, 2.5], "target": [0, 0, 0.3], "fov_y_deg": 50},
  "light": {"position": [4, -6, 8]},
  "render": {"width": 960, "height": 540, "shading": "phong", "background": [0.3, 0.35, 0.4]},
  "objects": [
    {"name": "floor", "shape": "plane", "segments": 4, "position": [0, 0, -1], "scale": [8, 8, 1],
     "material": {"color": [1, 1, 1], "ks": 0.1},
     "texture": {"type": "procedural", "function": "checker", "frequency": 1}},
    {"name": "ball", "shape": "sphere", "segments": 48, "position": [0, 0, 0.3],
     "material": {"color": [1, 1, 1]}, "texture": {"type": "image", "image": "uvgrid.png"}}
  ]
}
JSON

timeout 120 "$bin" scene.json --width $W --height $H --stats stats.csv >stdout.txt 2>stderr.txt &
viewer=$!
wid=$(timeout 30 xdotool search --sync --onlyvisible --name texview | head -1)
check "the viewer window appears" test -n "$wid"
if [ -z "$wid" ]; then kill "$viewer" 2>/dev/null; cat stderr.txt; exit 1; fi
xdotool windowfocus --sync "$wid"
xdotool mousemove --window "$wid" $((W / 2)) $((H / 2 + 40))
check "frames are being drawn" wait_for 30 rows 4

xdotool key F12
check "F12 saves a screenshot and says where" wait_for 10 shots 1
before=$(tail -1 stats.csv)

xdotool keydown w
sleep 0.6
xdotool keyup w
sleep 0.3
moved=$(tail -1 stats.csv)
xdotool key t
sleep 0.5
xdotool key F12
check "second F12 screenshot" wait_for 10 shots 2
after_t=$(tail -1 stats.csv)

# A look to the right: hold the right button and move the mouse.
xdotool mousedown 3
sleep 0.2
for i in 1 2 3 4 5; do xdotool mousemove_relative -- 12 0; sleep 0.05; done
xdotool mouseup 3
sleep 0.3
looked=$(tail -1 stats.csv)
# The coursework's K turns right while held; Home returns to the scene's camera.
xdotool keydown k
sleep 0.4
xdotool keyup k
sleep 0.2
turned=$(tail -1 stats.csv)
xdotool key Home
sleep 0.3
homed=$(tail -1 stats.csv)
# Click the sphere (the middle of the view), delete it.
xdotool mousemove --window "$wid" $((W / 2)) $((H / 2 + 40))
sleep 0.2
xdotool click 1
sleep 0.4
xdotool key Delete
sleep 0.4
deleted=$(tail -1 stats.csv)

xdotool key ctrl+q
sleep 0.5
check "Ctrl+Q with unsaved changes waits for an answer" kill -0 "$viewer"
xdotool key d
wait "$viewer"
rc=$?
check "the viewer exits 0 after Ctrl+Q, D (discard)" test $rc -eq 0

# Camera columns: 18-20 position, 21-23 target; 17 textures; 13 triangles in.
read -r -a vec < <(python3 - "$before" "$moved" "$looked" "$turned" "$homed" <<'PY'
import sys, math
def cam(row):
    f = row.split(",")
    return [float(x) for x in f[17:20]], [float(x) for x in f[20:23]]
(p0, t0), (p1, t1), (p2, t2), (p3, t3), (p4, t4) = [cam(a) for a in sys.argv[1:6]]
sub = lambda a, b: [x - y for x, y in zip(a, b)]
dot = lambda a, b: sum(x * y for x, y in zip(a, b))
norm = lambda a: math.sqrt(dot(a, a))
fwd = sub(t0, p0); fwd = [x / norm(fwd) for x in fwd]
d = sub(p1, p0)
along = dot(d, fwd)
side = norm(sub(d, [along * x for x in fwd]))
d1 = sub(t1, p1); d2 = sub(t2, p2)
turn = math.degrees(math.atan2(d1[0] * d2[1] - d1[1] * d2[0], d1[0] * d2[0] + d1[1] * d2[1]))
d3 = sub(t3, p3)
kturn = math.degrees(math.atan2(d2[0] * d3[1] - d2[1] * d3[0], d2[0] * d3[0] + d2[1] * d3[1]))
home = norm(sub(p4, [0, -6, 2.5])) + norm(sub(t4, [0, 0, 0.3]))
print(f"{along:.4f} {side:.6f} {turn:.3f} {norm(sub(p2, p1)):.6f} {kturn:.3f} {home:.6f}")
PY
)
echo "     flew ${vec[0]} along the view, ${vec[1]} sideways; the look turned ${vec[2]} deg and moved ${vec[3]}"
check "holding W flew forward" python3 -c "import sys; sys.exit(0 if float('${vec[0]}') > 0.05 else 1)"
check "the flight stayed on the view direction" python3 -c "import sys; sys.exit(0 if float('${vec[1]}') < 1e-3 else 1)"
check "right-drag turned the view right" python3 -c "import sys; sys.exit(0 if float('${vec[2]}') < -1 else 1)"
check "looking did not move the camera" python3 -c "import sys; sys.exit(0 if float('${vec[3]}') < 1e-6 else 1)"
echo "     holding K turned ${vec[4]} deg; after Home the camera is ${vec[5]} from the scene's"
check "holding K (coursework key) turned right" python3 -c "import sys; sys.exit(0 if float('${vec[4]}') < -5 else 1)"
check "Home reset the camera to the scene's" python3 -c "import sys; sys.exit(0 if float('${vec[5]}') < 1e-5 else 1)"
check "textures were on before T" test "$(echo "$before" | cut -d, -f17)" = 1
check "T switched textures off" test "$(echo "$after_t" | cut -d, -f17)" = 0
tri_before=$(echo "$looked" | cut -d, -f13) tri_after=$(echo "$deleted" | cut -d, -f13)
check "stdout names the selected sphere" grep -q "selected 1: ball" stdout.txt
check "Delete removed it ($tri_before -> $tri_after triangles in)" test "$tri_after" -lt "$tri_before"

mapfile -t shot < <(sed -n 's/.*screenshot saved to //p' stdout.txt)
"$bin" render scene.json -o textured_start.png --width $W --height $H >/dev/null
n=$(differing "${shot[0]}" textured_start.png)
check "first F12 frame equals the textured render at the start camera ($n pixels differ)" le "$n" $((W * H / 1000))

pos=$(echo "$after_t" | cut -d, -f18-20) tgt=$(echo "$after_t" | cut -d, -f21-23)
"$bin" render scene.json -o untextured_moved.png --width $W --height $H --set render.textures=false \
  --set "camera.position=[$pos]" --set "camera.target=[$tgt]" >/dev/null
"$bin" render scene.json -o textured_moved.png --width $W --height $H \
  --set "camera.position=[$pos]" --set "camera.target=[$tgt]" >/dev/null
n=$(differing "${shot[1]}" untextured_moved.png)
check "second F12 frame equals the untextured render at the moved camera ($n pixels differ)" le "$n" $((W * H / 1000))
n=$(differing "${shot[1]}" textured_moved.png)
check "and differs clearly from the textured one ($n pixels differ)" ge "$n" $((W * H / 5))
n=$(differing textured_start.png textured_moved.png)
check "the moved camera sees a different picture ($n pixels differ)" ge "$n" $((W * H / 20))

if [ $fails -ne 0 ]; then
  echo "$fails viewer input check(s) failed; viewer stderr:"; cat stderr.txt; exit 1
fi
echo "all viewer input checks passed"

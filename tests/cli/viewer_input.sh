#!/usr/bin/env bash
# Real input events into the viewer window (xdotool, through the X server's XTEST extension).
# The steps, and what --stats, stdout and the F12 screenshots must show afterwards:
#   F12; hold W; T; F12    the camera flew forward along its view direction; the first screenshot
#                          equals `texview render` (textured, start camera), the second equals the
#                          untextured render at the moved camera and differs clearly from the
#                          textured render there
#   right-drag; hold K     the view turned right (mouse look, then the coursework key), in place
#   Home                   the camera is the scene's again
#   click the sphere; F    the sphere is selected and framed (target at its centre)
#   O; left-drag; wheel    orbit: same distance and target while dragging, 0.85^2 after 2 notches
#   Ctrl+D; Delete         one more sphere's triangles, then back
#   R; hold W; R; Home; P  a recorded path replays to where the recording ended
#   resize                 the frame is rendered at the new window size
#   minimise, restore      no frames while minimised (WM_STATE set as a window manager does)
#   Ctrl+Q; D              the unsaved-changes prompt waits, D discards, the viewer exits 0
# It runs on its own private X server so that no other window can take the keyboard focus.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$(realpath "$1") src=$(realpath "$2") out=$(realpath -m "$3")/viewer_input
if [ -z "${TEXVIEW_PRIVATE_X:-}" ]; then
  TEXVIEW_PRIVATE_X=1 exec xvfb-run -a -s "-screen 0 1280x1024x24 -r" bash "$0" "$@"
fi
require_tools xdotool compare python3
rm -rf "$out"
mkdir -p "$out"
cd "$out" || exit 1
differing() {  # pixels differing by more than 1%; a missing image counts as all of them
  local n
  n=$(compare -metric AE -fuzz 1% "$1" "$2" null: 2>&1)
  if [[ "$n" =~ ^[0-9]+$ ]]; then echo "$n"; else echo 999999999; fi
}
le() { [ "$1" -le "$2" ]; }
ge() { [ "$1" -ge "$2" ]; }
rows() { [ "$(wc -l <stats.csv)" -ge "$1" ]; }
said() { [ "$(grep -c "$1" stdout.txt)" -ge "$2" ]; }
# Everything waits for drawn frames rather than for fixed times, so a slow build (a sanitizer
# build draws about one frame a second) sees every press, hold and drag.
frames() { wait_for 120 rows $(($(wc -l <stats.csv) + $1)) || echo "FAIL: no new frames for 120 s" >&2; }
snap() { frames 2; tail -1 stats.csv; }  # the stats row of a frame drawn after the last input
hold() { xdotool keydown "$1"; sleep "$2"; frames 2; xdotool keyup "$1"; frames 1; }
drag() {  # drag BUTTON DX: press, move right in 5 steps, release, a frame between each
  xdotool mousedown "$1"; frames 1
  for i in 1 2 3 4 5; do xdotool mousemove_relative -- $(($2 / 5)) 0; frames 1; done
  xdotool mouseup "$1"; frames 1
}
press() { xdotool key "$@"; frames 2; }
W=960 H=540
# set_wm_state WINDOW 3|1: minimise or restore, as a window manager marks it
cat >wm_state.py <<'PY'
# Sets WM_STATE on a window the way a window manager does when it minimises (3) or restores (1) it.
import ctypes as C, sys
x = C.cdll.LoadLibrary("libX11.so.6")
x.XOpenDisplay.restype = C.c_void_p
x.XOpenDisplay.argtypes = [C.c_char_p]
x.XInternAtom.argtypes = [C.c_void_p, C.c_char_p, C.c_int]
x.XInternAtom.restype = C.c_ulong
x.XChangeProperty.argtypes = [C.c_void_p, C.c_ulong, C.c_ulong, C.c_ulong, C.c_int, C.c_int, C.c_void_p, C.c_int]
x.XFlush.argtypes = x.XCloseDisplay.argtypes = [C.c_void_p]
d = x.XOpenDisplay(None)
if not d:
    sys.exit("cannot open the display")
state = (C.c_long * 2)(int(sys.argv[2]), 0)
wm_state = x.XInternAtom(d, b"WM_STATE", 0)
x.XChangeProperty(d, int(sys.argv[1]), wm_state, wm_state, 32, 0, state, 2)
x.XFlush(d)
x.XCloseDisplay(d)
PY
set_wm_state() { python3 wm_state.py "$@"; }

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

timeout 900 "$bin" scene.json --width $W --height $H --stats stats.csv >stdout.txt 2>stderr.txt &
viewer=$!
wid=$(timeout 30 xdotool search --sync --onlyvisible --name texview | head -1)
check "the viewer window appears" test -n "$wid"
if [ -z "$wid" ]; then kill "$viewer" 2>/dev/null; cat stderr.txt; exit 1; fi
xdotool windowfocus --sync "$wid"
xdotool mousemove --window "$wid" $((W / 2)) $((H / 2))
check "frames are being drawn" wait_for 30 rows 4

press F12
check "F12 saves a screenshot and says where" wait_for 60 said 'screenshot saved to' 1
start=$(snap)
hold w 0.6
moved=$(snap)
# Moving may coarsen the "auto" levels (app/motion_quality.h); once still, the scene's tolerance.
check "stats name the LOD tolerance drawn with" grep -q ',target_z,lod_tolerance_px$' stats.csv
check "after the move the frame is drawn at the scene's tolerance (0.5)" test "$(echo "$moved" | cut -d, -f24)" = "0.5"
press t
press F12
check "second F12 screenshot" wait_for 60 said 'screenshot saved to' 2
untextured=$(snap)

drag 3 60
looked=$(snap)
hold k 0.4
turned=$(snap)
press Home
homed=$(snap)

xdotool mousemove --window "$wid" $((W / 2)) $((H / 2))
frames 1
xdotool click 1
frames 2
press f
framed=$(snap)
press o
drag 1 60
orbited=$(snap)
xdotool click 4
frames 1
xdotool click 4
zoomed=$(snap)
press o
press ctrl+d
duplicated=$(snap)
press Delete
deleted=$(snap)

press r
hold s 0.4
press r
recorded=$(snap)
check "R, R records a path and says so" wait_for 60 said 'recorded [0-9]* keyframes' 1
press Home
press p
check "P plays it to the end" wait_for 60 said 'path playback finished' 1
replayed=$(snap)

xdotool windowsize --sync "$wid" 640 360
resized=$(snap)
check "resizing the window renders at the new size" test "$(echo "$resized" | cut -d, -f11-12)" = "640,360"

check "the window can be marked minimised" set_wm_state "$wid" 3
sleep 0.3
n1=$(wc -l <stats.csv)
sleep 1
n2=$(wc -l <stats.csv)
check "a minimised window draws no frames ($n1 -> $n2 stats rows in 1 s)" test "$n2" -le $((n1 + 1))
set_wm_state "$wid" 1
check "restored, it draws again" wait_for 60 rows $((n2 + 3))

xdotool key ctrl+q
frames 2  # a whole frame has read Ctrl+Q (a fixed sleep could let D reach the camera first)
check "Ctrl+Q with unsaved changes waits for an answer" kill -0 "$viewer"
xdotool key d
wait "$viewer"
rc=$?
check "the viewer exits 0 after Ctrl+Q, D (discard)" test $rc -eq 0

# Stats columns (1-based): 13 triangles in, 17 textures, 18-20 camera position, 21-23 target.
python3 - "$start" "$moved" "$looked" "$turned" "$homed" "$framed" "$orbited" "$zoomed" "$recorded" "$replayed" \
  >camera_checks.txt <<'PY'
import sys, math
def cam(row):
    f = row.split(",")
    return [float(x) for x in f[17:20]], [float(x) for x in f[20:23]]
start, moved, looked, turned, homed, framed, orbited, zoomed, recorded, replayed = [cam(a) for a in sys.argv[1:]]
looked_row, turned_row = sys.argv[3].split(","), sys.argv[4].split(",")
sub = lambda a, b: [x - y for x, y in zip(a, b)]
dot = lambda a, b: sum(x * y for x, y in zip(a, b))
norm = lambda a: math.sqrt(dot(a, a))
def yaw(a, b):  # signed turn in degrees about +z from view direction a to b
    return math.degrees(math.atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1]))
view = lambda c: sub(c[1], c[0])
fwd = [x / norm(view(start)) for x in view(start)]
d = sub(moved[0], start[0])
along = dot(d, fwd)
side = norm(sub(d, [along * x for x in fwd]))
ball = [0, 0, 0.3]
out = {
    "flew_along": along, "flew_sideways": side,
    "look_deg": yaw(view(moved), view(looked)), "look_moved": norm(sub(looked[0], moved[0])),
    "k_deg": yaw(view(looked), view(turned)),
    "home_error": norm(sub(homed[0], [0, -6, 2.5])) + norm(sub(homed[1], ball)),
    "framed_target_error": norm(sub(framed[1], ball)), "framed_distance": norm(sub(framed[0], ball)),
    "orbit_deg": yaw(sub(framed[0], ball), sub(orbited[0], ball)),
    "orbit_distance_change": abs(norm(sub(orbited[0], ball)) - norm(sub(framed[0], ball))),
    "orbit_target_error": norm(sub(orbited[1], ball)),
    "zoom_ratio": norm(sub(zoomed[0], ball)) / norm(sub(orbited[0], ball)),
    "replay_error": norm(sub(replayed[0], recorded[0])) + norm(sub(replayed[1], recorded[1])),
    "record_moved": norm(sub(recorded[0], zoomed[0])),
}
# K turns at 90 degrees a second of frame time (each frame's step capped at 0.25 s), for as long as
# the hold lasted, which a loaded machine stretches: sum the turn frame by frame between the two
# rows (no wrap past 180) and bound it by the time that passed, not by a fixed angle.
rows = [r.split(",") for r in open("stats.csv").read().split("\n")[1:] if r]
f0, f1 = int(looked_row[0]), int(turned_row[0])
seq = [r for r in rows if f0 <= int(r[0]) <= f1]
view_of = lambda r: sub([float(x) for x in r[20:23]], [float(x) for x in r[17:20]])
out["k_deg"] = sum(yaw(view_of(a), view_of(b)) for a, b in zip(seq, seq[1:]))
out["k_most_deg"] = 90 * (float(turned_row[1]) - float(looked_row[1])) + 1
for k, v in out.items(): print(f"{k} {v:.6f}")
PY
cat camera_checks.txt | sed 's/^/     /'
val() { awk -v k="$1" '$1 == k {print $2}' camera_checks.txt; }
within() { python3 -c "import sys; v=float(sys.argv[1]); sys.exit(0 if float(sys.argv[2]) <= v <= float(sys.argv[3]) else 1)" "$(val "$1")" "$2" "$3"; }
check "holding W flew forward" within flew_along 0.05 100
check "the flight stayed on the view direction" within flew_sideways 0 1e-3
check "right-drag turned the view right" within look_deg -20 -1
check "looking did not move the camera" within look_moved 0 1e-6
check "holding K (coursework key) turned right, at most 90 degrees a second" within k_deg "-$(val k_most_deg)" -5
check "Home reset the camera to the scene's" within home_error 0 1e-5
check "F framed the selected sphere" within framed_target_error 0 1e-4
# F frames into the part of the window the panels leave free: 960 - 2 x 310 = 340 px of the 960,
# so the sphere fits a half-width of atan(tan 25 deg x 340 / 540) = 16.4 deg, not the height's 25.
check "F put it at the framing distance for the free part (1/sin 16.4 deg x 1.05 = 3.727)" within framed_distance 3.717 3.737
check "orbit drag swung the camera around the sphere" within orbit_deg -30 -5
check "orbit kept the distance" within orbit_distance_change 0 1e-3
check "orbit kept looking at the sphere" within orbit_target_error 0 1e-4
check "two wheel notches zoomed in by 0.85^2" within zoom_ratio 0.715 0.73
check "recording moved the camera (S held)" within record_moved 0.05 100
check "P replayed the path to where the recording ended" within replay_error 0 1e-3

check "textures were on at the start" test "$(echo "$start" | cut -d, -f17)" = 1
check "T switched textures off" test "$(echo "$untextured" | cut -d, -f17)" = 0
check "the click selected the sphere (stdout)" grep -q "selected 1: ball" stdout.txt
tri=$(echo "$orbited" | cut -d, -f13) tri_dup=$(echo "$duplicated" | cut -d, -f13) tri_del=$(echo "$deleted" | cut -d, -f13)
check "Ctrl+D duplicated the sphere ($tri -> $tri_dup triangles in)" test $((tri_dup - tri)) -ge 1000
check "Delete removed the copy ($tri_dup -> $tri_del)" test "$tri_del" -eq "$tri"

mapfile -t shot < <(sed -n 's/.*screenshot saved to //p' stdout.txt)
"$bin" render scene.json -o textured_start.png --width $W --height $H >/dev/null
n=$(differing "${shot[0]}" textured_start.png)
check "first F12 frame equals the textured render at the start camera ($n pixels differ)" le "$n" $((W * H / 1000))
pos=$(echo "$untextured" | cut -d, -f18-20) tgt=$(echo "$untextured" | cut -d, -f21-23)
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
  echo "$fails viewer input check(s) failed; viewer stdout and stderr:"; cat stdout.txt stderr.txt; exit 1
fi
echo "all viewer input checks passed"

#!/usr/bin/env bash
# The viewer as a new user meets it (issue 28 §9), checked on screenshots of the window and on
# what it says:
#   the recovery prompt, D held    D answers "Discard" and does not strafe the camera afterwards
#   a texture that is missing      its message is in the Messages log, on screen at the view panel's foot
#   a light behind the camera      a marker at the edge of the free part of the window points at it
#   Ctrl+E with no camera path     says there is none and how to record one
#   the same .obj dropped twice    the second lands beside the first, not inside it
#   N                              the panels fold to tabs, and the view beneath them shows
# It runs on its own private X server so that no other window can take the keyboard focus.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$(realpath "$1") src=$(realpath "$2") out=$(realpath -m "$3")/viewer_usability
if [ -z "${TEXVIEW_PRIVATE_X:-}" ]; then
  TEXVIEW_PRIVATE_X=1 exec xvfb-run -a -s "-screen 0 1280x1024x24 -r" bash "$0" "$@"
fi
require_tools xdotool import convert python3
rm -rf "$out"
mkdir -p "$out"
cd "$out" || exit 1
export XDG_STATE_HOME="$out/state"
said() { grep -q -- "$1" "$2"; }
snap() { frames 2; tail -1 stats.csv; }
W=960 H=540
shot() { frames 2; import -window "$wid" "$1"; }
# count_pixels PNG X0 Y0 X1 Y1 R G B TOLERANCE: pixels of the region within TOLERANCE of the colour
count_pixels() {
  convert "$1" -crop "$(($4 - $2))x$(($5 - $3))+$2+$3" +repage -depth 8 rgb:- |
    python3 -c "
import sys
d = sys.stdin.buffer.read(); r, g, b, t = (int(a) for a in sys.argv[1:])
print(sum(1 for i in range(0, len(d), 3) if abs(d[i] - r) <= t and abs(d[i + 1] - g) <= t and abs(d[i + 2] - b) <= t))
" "$6" "$7" "$8" "$9"
}

# Grey objects on a dark blue ground, the light behind the camera, and a texture that is missing.
cat >scene.json <<'JSON'
{"camera": {"position": [0, -6, 2], "target": [0, 0, 0], "fov_y_deg": 50},
 "light": {"position": [0, -12, 3]},
 "render": {"width": 960, "height": 540, "background": [0.1, 0.12, 0.2]},
 "objects": [
  {"name": "ball", "shape": "sphere", "segments": 24, "material": {"color": [0.5, 0.5, 0.5]}},
  {"name": "box", "shape": "cube", "segments": 1, "position": [2.5, 1, 0], "material": {"color": [0.5, 0.5, 0.5]},
   "texture": {"type": "image", "image": "missing_texture.png"}}]}
JSON
# Unsaved changes "from a session that did not end normally", so the recovery prompt opens.
sed 's/"segments": 24/"segments": 32/' scene.json >.scene.json.recovery.json

start_viewer scene.json --width $W --height $H
check "the missing texture is reported" wait_for 60 said "missing_texture.png" stderr.txt

# D answers the prompt; held on for a few frames, it must not reach the camera (stats 18-20).
before=$(snap | cut -d, -f18-20)
xdotool keydown d
frames 8
xdotool keyup d
after=$(snap | cut -d, -f18-20)
check "D discarded the recovered changes" test ! -e .scene.json.recovery.json
check "the D that answered the prompt did not move the camera ($before -> $after)" test "$before" = "$after"
xdotool keydown d
frames 4
xdotool keyup d
moved=$(snap | cut -d, -f18-20)
check "a D pressed afterwards does strafe ($after -> $moved)" test "$after" != "$moved"
xdotool key Home
frames 2

# The Messages log at the view panel's foot (above the status bar, which shows the last message in
# the same red): the missing texture's line in the log's red, (255, 115, 102).
shot ui.png
log_red=$(count_pixels ui.png $((W - 300)) $((H - 150)) $W $((H - 30)) 255 115 102 40)
check "the texture's message is on screen in the Messages log ($log_red red pixels)" test "$log_red" -ge 40

# The light is behind the camera: its marker, in the gizmo's yellow (255, 230, 120), inside the
# part of the window between the panels.
marker=$(count_pixels ui.png 310 20 $((W - 310)) $((H - 26)) 255 230 120 30)
check "a marker points at the light behind the camera ($marker yellow pixels)" test "$marker" -ge 30

# Ctrl+E without a camera path.
xdotool key ctrl+e
check "Ctrl+E without a camera path says there is none and how to record one" \
  wait_for 60 said "there is no camera path to export yet: press R to record one" stdout.txt
hold Return
hold Escape
check "and exports nothing" test -z "$(grep exporting stdout.txt)"

# The same model dropped twice: the second beside the first (positions from the log).
drop_files() { python3 "$src/tests/cli/lib/xdnd_drop.py" "$@"; }
drop_files "$wid" $((W / 2)) $((H / 2)) "$src/assets/models/knot.obj"
check "a dropped model is added" wait_for 60 said "knot.obj: .* added at" stdout.txt
drop_files "$wid" $((W / 2)) $((H / 2)) "$src/assets/models/knot.obj"
wait_for 60 test "$(grep -c 'knot.obj: .* added at' stdout.txt)" -ge 2
mapfile -t at < <(sed -n 's/.*knot.obj: .* added at (\(.*\))$/\1/p' stdout.txt)
apart=$(python3 -c "
import math, sys
a, b = ([float(x) for x in s.split(',')] for s in sys.argv[1:3])
print(f'{math.dist(a, b):.3f}')" "${at[0]:-0,0,0}" "${at[1]:-0,0,0}")
# The knot's box, at the size a model is added, is 2 units across the view.
check "the second model landed beside the first, $apart units away (${at[0]:-} / ${at[1]:-})" \
  python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) >= 2 else 1)" "$apart"

# N folds both panels: the view shows where the editor stood.
shot unfolded.png
hold n
shot folded.png
editor() { convert "$1" -crop 300x400+0+40 +repage "$2"; }
editor unfolded.png a.png
editor folded.png b.png
changed=$(compare -metric AE -fuzz 5% a.png b.png null: 2>&1)
check "N folded the editor panel: ${changed:-?} of 120000 pixels changed where it stood" \
  test "${changed:-0}" -ge 60000 2>/dev/null
hold n
shot unfolded_again.png
editor unfolded_again.png c.png
back=$(compare -metric AE -fuzz 5% a.png c.png null: 2>&1)
check "N again unfolded it (${back:-?} pixels differ from before)" test "${back:-999999}" -le 6000 2>/dev/null

xdotool key ctrl+q
frames 3
xdotool key d  # the prompt reads the key's press from the viewer's own queue
wait "$viewer"
check "the viewer exits 0 after Ctrl+Q, D (discard)" test $? -eq 0

if [ $fails -ne 0 ]; then
  echo "$fails viewer usability check(s) failed; viewer stdout and stderr:"; cat stdout.txt stderr.txt; exit 1
fi
echo "all viewer usability checks passed"

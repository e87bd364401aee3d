#!/usr/bin/env bash
# The viewer's camera-path export (docs/export.md, docs/viewer.md), driven by real key events:
#   Ctrl+E, a folder's name   refused before rendering, nothing written (issue 29 W3)
#   Ctrl+E, a pattern, Return   the frames written in the background are byte for byte those of
#                               `texview render --path --fps` (the command line's export)
#   Ctrl+E, a video, Return     frames keep being drawn while it exports (the viewer stays usable)
#   Ctrl+E, C                   the export stops; the video plays and holds the frames it says
#   Ctrl+E, a video; SIGTERM    quitting mid-export stops it the same way
# It runs on its own private X server so that no other window can take the keyboard focus.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$(realpath "$1") src=$(realpath "$2") out=$(realpath -m "$3")/viewer_export
if [ -z "${TEXVIEW_PRIVATE_X:-}" ]; then
  TEXVIEW_PRIVATE_X=1 exec xvfb-run -a -s "-screen 0 1280x1024x24 -r" bash "$0" "$@"
fi
require_tools xdotool ffprobe python3
rm -rf "$out"
mkdir -p "$out"
cd "$out" || exit 1
said() { grep -q -- "$1" "$2"; }
frames_in() { ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$1"; }
export_to() {  # export_to NAME: Ctrl+E, the file name in place of the dialog's, Return
  xdotool key ctrl+e
  frames 3
  hold ctrl+a
  xdotool type --delay 20 "$1"
  frames 1
  hold Return
}

# A scene of the default's objects at 320x180 (the export's size: the scene's render size), and a
# 1 s path; the video's path is the soak's 24 s one, long enough to stop half-way.
python3 - "$src/assets/scenes/default.json" <<'PY' >scene.json
import json, sys
s = json.load(open(sys.argv[1]))
s.setdefault("render", {}).update({"width": 320, "height": 180})
print(json.dumps(s))
PY
printf '{"keyframes": [{"time": 0, "position": [0,-30,12], "target": [0,0,0]},
  {"time": 1, "position": [14,-22,9], "target": [1,0,0], "fov_y_deg": 45}]}' >path.json
"$bin" render scene.json --path path.json --fps 30 -o cli/%03d.png >/dev/null 2>&1
check "the command line exports the path (30 frames)" test "$(ls cli | wc -l)" -eq 30

timeout 900 "$bin" scene.json --width 960 --height 540 --play path.json --stats stats.csv >stdout.txt 2>stderr.txt &
viewer=$!
wid=$(timeout 30 xdotool search --sync --onlyvisible --name texview | head -1)
check "the viewer window appears" test -n "$wid"
if [ -z "$wid" ]; then kill "$viewer" 2>/dev/null; cat stderr.txt; exit 1; fi
xdotool windowfocus --sync "$wid"
xdotool mousemove --window "$wid" 480 270
check "frames are being drawn" wait_for 30 rows 4

# A video named as a folder is refused before anything is rendered (issue 29 W3), nothing left.
mkdir folder.mp4
export_to 'folder.mp4'
check "a video named as a folder is refused, naming it" wait_for 60 said 'export: folder.mp4 is a folder' stderr.txt
check "before anything is rendered" test -z "$(grep 'exporting folder.mp4' stdout.txt)"
check "and nothing is left in it" test -z "$(ls -A folder.mp4)"
xdotool key Escape
frames 2

export_to 'viewer/%03d.png'
check "the export starts and says how many frames" wait_for 60 said 'exporting viewer/%03d.png: 30 frames' stdout.txt
check "and says when it is done" wait_for 120 said 'exported viewer/%03d.png (30 frames' stdout.txt
check "the viewer's frames are the command line's, byte for byte" diff -r cli viewer

kill -TERM "$viewer"
wait "$viewer"
check "the viewer exits 0 on SIGTERM" test $? -eq 0

# A long video (the soak's path slowed to 120 s, 3600 frames, loaded by --play, so that even a
# fast machine is still exporting when C comes): the viewer keeps drawing while it exports, and
# C in the dialog stops it.
python3 - "$src/tools/soak_path.json" <<'PY' >long.json
import json, sys
p = json.load(open(sys.argv[1]))
for k in p["keyframes"]:
    k["time"] *= 5
print(json.dumps(p))
PY
timeout 900 "$bin" scene.json --width 960 --height 540 --play long.json --stats stats.csv >stdout.txt 2>stderr.txt &
viewer=$!
wid=$(timeout 30 xdotool search --sync --onlyvisible --name texview | head -1)
xdotool windowfocus --sync "$wid"
check "frames are being drawn again" wait_for 30 rows 4
export_to 'long.mkv'
check "the video export starts (3600 frames)" wait_for 60 said 'exporting long.mkv: 3600 frames' stdout.txt
before=$(wc -l <stats.csv)
frames 10
during=$(wc -l <stats.csv)
running=$(grep -c 'exported long.mkv\|export stopped' stdout.txt)
check "the viewer drew $((during - before)) frames while exporting" test "$running" -eq 0 -a $((during - before)) -ge 10
xdotool key ctrl+e
frames 3
hold c
check "C in the dialog stops the export" wait_for 120 said 'export stopped: long.mkv holds the first' stdout.txt
held=$(sed -n 's/.*long.mkv holds the first \([0-9]*\) of 3600 frames.*/\1/p' stdout.txt)
check "the stopped video plays and holds the $held frames it says" test "$(frames_in long.mkv)" = "${held:-none}"
xdotool key Escape
frames 2

# Quitting while exporting stops the export the same way.
export_to 'quit.mp4'
check "another export starts" wait_for 60 said 'exporting quit.mp4: 3600 frames' stdout.txt
frames 5
kill -TERM "$viewer"
wait "$viewer"
check "the viewer exits 0 when stopped mid-export" test $? -eq 0
held=$(sed -n 's/.*quit.mp4 holds the first \([0-9]*\) of 3600 frames.*/\1/p' stdout.txt)
check "and says what the video holds" test -n "$held"
check "which plays: $held frames" test "$(frames_in quit.mp4)" = "${held:-none}"
check "no partial file is left" test -z "$(ls | grep partial)"

echo "$fails failed"
[ "$fails" -eq 0 ]

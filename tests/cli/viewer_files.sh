#!/usr/bin/env bash
# Files through the viewer's own input, on a private X server (xdotool, plus a WM_DELETE_WINDOW
# message sent the way a window manager's close button sends it):
#   a scene whose texture is missing      the error is shown (stderr mirrors the UI's messages)
#   Ctrl+O a bad scene                    the error names the field; the scene is unchanged
#   Ctrl+O a good scene                   it is opened (other triangles in)
#   drop a.json, then b.json on the window  each is opened
#   click the cube, drop a broken PNG     the error names the file; the texture is unchanged
#   drop a good PNG                       it becomes the cube's texture, stored relative to the scene
#   T, then Ctrl+S while the save fails   the error says why; the file on disk is unchanged
#   Ctrl+Shift+S c.json                   saved as c.json
#   T, close the window, Esc              the unsaved-changes prompt stays; the viewer runs on
#   close the window, S                   it saves c.json (previous version as c.json.bak), exits 0
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$(realpath "$1") src=$(realpath "$2") out=$(realpath -m "$3")/viewer_files
if [ -z "${TEXVIEW_PRIVATE_X:-}" ]; then
  TEXVIEW_PRIVATE_X=1 exec xvfb-run -a -s "-screen 0 1280x1024x24 -r" bash "$0" "$@"
fi
require_tools xdotool python3
rm -rf "$out"
mkdir -p "$out"
cd "$out" || exit 1
said() { grep -q -- "$1" "$2"; }
triangles() { frames 2; tail -1 stats.csv | cut -d, -f13; }
close_window() {  # what a window manager sends when its close button is pressed
  python3 - "$1" <<'PY'
import ctypes, sys
x = ctypes.cdll.LoadLibrary("libX11.so.6")
x.XOpenDisplay.restype = ctypes.c_void_p
x.XInternAtom.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int]
x.XInternAtom.restype = ctypes.c_ulong
class ClientMessage(ctypes.Structure):
    _fields_ = [("type", ctypes.c_int), ("serial", ctypes.c_ulong), ("send_event", ctypes.c_int),
                ("display", ctypes.c_void_p), ("window", ctypes.c_ulong), ("message_type", ctypes.c_ulong),
                ("format", ctypes.c_int), ("data", ctypes.c_long * 5)]
class Event(ctypes.Union):
    _fields_ = [("xclient", ClientMessage), ("pad", ctypes.c_long * 24)]
x.XSendEvent.argtypes = [ctypes.c_void_p, ctypes.c_ulong, ctypes.c_int, ctypes.c_long, ctypes.POINTER(Event)]
x.XFlush.argtypes = x.XCloseDisplay.argtypes = [ctypes.c_void_p]
d = x.XOpenDisplay(None)
if not d: sys.exit("cannot open the display")
e = Event()
e.xclient.type = 33  # ClientMessage
e.xclient.window = int(sys.argv[1])
e.xclient.message_type = x.XInternAtom(d, b"WM_PROTOCOLS", 0)
e.xclient.format = 32
e.xclient.data[0] = x.XInternAtom(d, b"WM_DELETE_WINDOW", 0)
x.XSendEvent(d, int(sys.argv[1]), 0, 0, ctypes.byref(e))
x.XFlush(d)
x.XCloseDisplay(d)
PY
}

# drop_files WINDOW X Y FILE...: what a file manager does when files are dropped (XDND)
drop_files() { python3 "$src/tests/cli/lib/xdnd_drop.py" "$@"; }

cat >a.json <<'JSON'
{"camera": {"position": [0, -6, 2.5], "target": [0, 0, 0]},
 "render": {"width": 640, "height": 360},
 "objects": [
   {"shape": "sphere", "segments": 16, "texture": {"type": "image", "image": "missing_texture.png"}},
   {"shape": "cube", "segments": 1, "position": [2.5, 0, 0]}]}
JSON
cat >b.json <<'JSON'
{"camera": {"position": [0, -6, 2.5], "target": [0, 0, 0]},
 "render": {"width": 640, "height": 360},
 "objects": [{"shape": "cube", "segments": 3}]}
JSON
cp b.json b_original.json
printf '{"objects": [{"shape": "cube", "material": {"kd": 1.7}}]}' >bad.json

timeout 900 "$bin" a.json --stats stats.csv >stdout.txt 2>stderr.txt &
viewer=$!
wid=$(timeout 30 xdotool search --sync --onlyvisible --name texview | head -1)
check "the viewer window appears" test -n "$wid"
if [ -z "$wid" ]; then kill "$viewer" 2>/dev/null; cat stderr.txt; exit 1; fi
xdotool windowfocus --sync "$wid"
xdotool mousemove --window "$wid" 320 200
check "frames are being drawn" wait_for 30 rows 4
check "a missing texture is reported" wait_for 60 said "texture missing_texture.png" stderr.txt
tri_a=$(triangles)

xdotool key ctrl+o
frames 3
hold ctrl+a
xdotool type --delay 30 bad.json
frames 1
hold Return
check "opening a bad scene names the field" wait_for 60 said "bad.json: objects\[0\].material.kd" stderr.txt
check "and says the current scene is unchanged" said "the current scene is unchanged" stderr.txt
xdotool key Escape
tri=$(triangles)
check "the scene is unchanged ($tri_a triangles in)" test "$tri" = "$tri_a"

xdotool key ctrl+o
frames 3
hold ctrl+a
xdotool type --delay 30 b.json
frames 1
hold Return
check "Ctrl+O opens a scene by path" wait_for 60 said "opened b.json" stdout.txt
tri_b=$(triangles)
check "the opened scene is drawn ($tri_a -> $tri_b triangles in)" test "$tri_b" != "$tri_a"

check "a.json can be dropped" drop_files "$wid" 320 180 a.json
check "dropping a .json opens it" wait_for 60 said "opened $out/a.json" stdout.txt
check "b.json can be dropped" drop_files "$wid" 320 180 b.json
check "and the dropped b.json is open again" wait_for 60 said "opened $out/b.json" stdout.txt
xdotool mousemove --window "$wid" 320 180
frames 1
xdotool click 1
check "the click selects the cube" wait_for 60 said "selected 0: cube" stdout.txt
head -c 200 "$src/assets/textures/checker.png" >broken.png
cp "$src/assets/textures/checker.png" mytex.png
check "broken.png can be dropped" drop_files "$wid" 320 180 broken.png
check "a broken image dropped on the window names the file" wait_for 60 said "broken.png: .*scene is unchanged" stderr.txt
check "mytex.png can be dropped" drop_files "$wid" 320 180 mytex.png
check "a good image becomes the selected object's texture" wait_for 60 said "texture mytex.png (512x512)" stdout.txt

xdotool key t
mkdir b.json.bak  # a folder where the backup must go: the save cannot keep it, so it fails
xdotool key ctrl+s
check "a failed save says why" wait_for 60 said "save failed: " stderr.txt
check "and leaves the old file intact" cmp -s b.json b_original.json
rmdir b.json.bak

xdotool key ctrl+shift+s
frames 3
hold ctrl+a
xdotool type --delay 30 c.json
frames 1
hold Return
check "Ctrl+Shift+S saves as another file" wait_for 60 said "saved c.json" stdout.txt
check "the saved-as scene has textures off" grep -Eq '"textures": *false' c.json
xdotool key t  # textures on again: unsaved once more

# Each step waits for two drawn frames (a whole frame has read it), not a fixed time: after a
# 0.6 s sleep a loaded machine could take S as a camera key before the question was up, and
# the viewer never exited.
check "the close message can be sent" close_window "$wid"
frames 2
check "closing with unsaved changes asks instead of quitting" kill -0 "$viewer"
xdotool key Escape
frames 2
check "Esc answers the question and the viewer runs on" kill -0 "$viewer"
close_window "$wid"
frames 2
xdotool key s
wait "$viewer"
rc=$?
check "closing again and answering S saves and exits 0 (exit $rc)" test $rc -eq 0
check "the failed save never touched b.json" cmp -s b.json b_original.json
check "S saved to the file saved as last (textures on again)" grep -Eq '"textures": *true' c.json
check "with the dropped texture, relative to the scene" grep -Eq '"image": *"mytex.png"' c.json
check "the previous version is kept as c.json.bak" grep -Eq '"textures": *false' c.json.bak
renders() { "$bin" render "$1" -o "$2" --width 64 --height 36 >/dev/null; }
check "the saved scene loads again" renders c.json c.png

if [ $fails -ne 0 ]; then
  echo "$fails viewer file check(s) failed; viewer stdout and stderr:"; cat stdout.txt stderr.txt; exit 1
fi
echo "all viewer file checks passed"

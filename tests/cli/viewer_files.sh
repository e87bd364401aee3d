#!/usr/bin/env bash
# Files through the viewer's own input, on a private X server (xdotool, plus a WM_DELETE_WINDOW
# message sent the way a window manager's close button sends it):
#   a scene whose texture is missing      the error is shown (stderr mirrors the UI's messages)
#   Ctrl+O a bad scene                    the error names the field; the scene is unchanged
#   Ctrl+O a good scene                   it is opened (other triangles in)
#   T, then Ctrl+S while the save fails   the error says why; the file on disk is unchanged
#   close the window, Esc                 the unsaved-changes prompt stays; the viewer runs on
#   close the window, S                   it saves (atomically, previous file as .bak) and exits 0
set -u
bin=$(realpath "$1") src=$(realpath "$2") out=$3/viewer_files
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
wait_for() {  # wait_for SECONDS COMMAND...: poll until the command succeeds
  local limit=$1; shift
  local i
  for ((i = 0; i < limit * 10; i++)); do "$@" && return 0; sleep 0.1; done
  return 1
}
rows() { [ "$(wc -l <stats.csv)" -ge "$1" ]; }
said() { grep -q -- "$1" "$2"; }
triangles() { sleep 0.3; tail -1 stats.csv | cut -d, -f13; }
hold() { xdotool keydown "$1"; sleep 0.2; xdotool keyup "$1"; }  # ImGui 1.86 samples keys once a frame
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

timeout 180 "$bin" a.json --stats stats.csv >stdout.txt 2>stderr.txt &
viewer=$!
wid=$(timeout 30 xdotool search --sync --onlyvisible --name texview | head -1)
check "the viewer window appears" test -n "$wid"
if [ -z "$wid" ]; then kill "$viewer" 2>/dev/null; cat stderr.txt; exit 1; fi
xdotool windowfocus --sync "$wid"
xdotool mousemove --window "$wid" 320 200
check "frames are being drawn" wait_for 30 rows 4
check "a missing texture is reported" wait_for 10 said "texture missing_texture.png" stderr.txt
tri_a=$(triangles)

xdotool key ctrl+o
sleep 0.5
hold ctrl+a
xdotool type --delay 30 bad.json
hold Return
check "opening a bad scene names the field" wait_for 10 said "bad.json: objects\[0\].material.kd" stderr.txt
check "and says the current scene is unchanged" said "the current scene is unchanged" stderr.txt
xdotool key Escape
tri=$(triangles)
check "the scene is unchanged ($tri_a triangles in)" test "$tri" = "$tri_a"

xdotool key ctrl+o
sleep 0.5
hold ctrl+a
xdotool type --delay 30 b.json
hold Return
check "Ctrl+O opens a scene by path" wait_for 10 said "opened b.json" stdout.txt
tri_b=$(triangles)
check "the opened scene is drawn ($tri_a -> $tri_b triangles in)" test "$tri_b" != "$tri_a"

xdotool key t
mkdir b.json.tmp  # the atomic save's temporary file cannot be created
xdotool key ctrl+s
check "a failed save says why" wait_for 10 said "save failed: " stderr.txt
check "and leaves the old file intact" cmp -s b.json b_original.json
rmdir b.json.tmp

check "the close message can be sent" close_window "$wid"
sleep 0.6
check "closing with unsaved changes asks instead of quitting" kill -0 "$viewer"
xdotool key Escape
sleep 0.6
check "Esc answers the question and the viewer runs on" kill -0 "$viewer"
close_window "$wid"
sleep 0.6
xdotool key s
wait "$viewer"
rc=$?
check "closing again and answering S saves and exits 0 (exit $rc)" test $rc -eq 0
check "the saved scene has textures off" grep -Eq '"textures": *false' b.json
check "the previous version is kept as b.json.bak" cmp -s b.json.bak b_original.json
renders() { "$bin" render "$1" -o "$2" --width 64 --height 36 >/dev/null; }
check "the saved scene loads again" renders b.json b.png

if [ $fails -ne 0 ]; then
  echo "$fails viewer file check(s) failed; viewer stdout and stderr:"; cat stdout.txt stderr.txt; exit 1
fi
echo "all viewer file checks passed"

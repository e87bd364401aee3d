#!/usr/bin/env bash
# Autosave and recovery, on a private X server:
#   T (an edit), wait for the autosave, SIGKILL    the recovery file holds the edit; the scene is untouched
#   start again, R                                   the edit is restored (textures off), marked unsaved
#   Ctrl+S                                           saved: the file has the edit, the recovery file is gone
#   start again                                      no recovery prompt (the viewer answers T at once)
#   an edit, SIGKILL, start again, D                 the recovery file is deleted, the scene unchanged
#   an untitled scene                                its recovery file is under $XDG_STATE_HOME/texview
# TEXVIEW_AUTOSAVE_S=1 shortens the 30 s interval so the test does not wait.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$(realpath "$1") src=$(realpath "$2") out=$(realpath -m "$3")/viewer_recovery
if [ -z "${TEXVIEW_PRIVATE_X:-}" ]; then
  TEXVIEW_PRIVATE_X=1 exec xvfb-run -a -s "-screen 0 1280x1024x24 -r" bash "$0" "$@"
fi
require_tools xdotool
rm -rf "$out"
mkdir -p "$out/state"
cd "$out" || exit 1
export TEXVIEW_AUTOSAVE_S=1 XDG_STATE_HOME="$out/state"
rows() { [ "$(wc -l <stats.csv)" -ge "$1" ]; }
frames() { wait_for 120 rows $(($(wc -l <stats.csv) + $1)) || echo "FAIL: no new frames for 120 s" >&2; }
hold() { xdotool keydown "$1"; sleep 0.1; frames 2; xdotool keyup "$1"; frames 1; }
said() { grep -q -- "$1" "$2"; }
start() {  # start ARGS...: the viewer with a stats file; sets $viewer and $wid
  rm -f stats.csv
  [ -e stdout.txt ] && cat stdout.txt stderr.txt >>earlier_runs.txt
  # The viewer itself, not a `timeout` wrapper: SIGKILL must reach the process that autosaves.
  "$bin" "$@" --stats stats.csv >stdout.txt 2>stderr.txt &
  viewer=$!
  wid=$(timeout 30 xdotool search --sync --onlyvisible --name texview | head -1)
  [ -n "$wid" ] || { echo "FAIL: no viewer window"; cat stderr.txt; exit 1; }
  xdotool windowfocus --sync "$wid"
  xdotool mousemove --window "$wid" 320 200
  wait_for 60 rows 4
}
cat >scene.json <<'JSON'
{"camera": {"position": [0, -6, 2.5], "target": [0, 0, 0]},
 "render": {"width": 480, "height": 270},
 "objects": [{"shape": "cube", "segments": 2, "texture": {"function": "checker"}}]}
JSON
cp scene.json original.json
recovery=.scene.json.recovery.json
trap 'kill -KILL $viewer 2>/dev/null' EXIT
viewer=
killed() {  # killed: SIGKILL the viewer and check it is gone
  kill -KILL "$viewer"; wait "$viewer" 2>/dev/null
  ! kill -0 "$viewer" 2>/dev/null
}

timeout 120 "$bin" scene.json --frames 2 --screenshot no/such/folder/shot.png >/dev/null 2>shot_err.txt
check "a screenshot into a missing folder exits 2 (it was 1)" test $? -eq 2
check "and says why" grep -q "screenshot not written: cannot write no/such/folder/shot.png: No such file or directory" shot_err.txt

start scene.json
hold t
check "the edit is made" wait_for 30 said "textures off" stdout.txt
check "the edit is autosaved within the interval" wait_for 30 grep -q '"textures": false' "$recovery"
check "SIGKILL ends the viewer" killed
check "SIGKILL leaves the scene file as it was" cmp -s scene.json original.json
check "and the recovery file holds the edit" grep -q '"textures": false' "$recovery"

start scene.json
frames 2
hold r
check "the restart restores the edit" wait_for 30 said "restored the unsaved changes" stdout.txt
xdotool key ctrl+s
check "Ctrl+S saves the restored scene" wait_for 30 said "saved scene.json" stdout.txt
check "the saved file has the edit" grep -q '"textures": false' scene.json
check "saving removes the recovery file" test ! -e "$recovery"
kill -TERM "$viewer"; wait "$viewer" 2>/dev/null

start scene.json
hold t
check "with no recovery file there is no prompt (T reaches the viewer)" wait_for 30 said "textures on" stdout.txt
check "that edit is autosaved too" wait_for 30 grep -q '"textures": true' "$recovery"
check "SIGKILL ends the viewer again" killed
cp scene.json before_discard.json
start scene.json
frames 2
for try in 1 2 3; do  # the prompt opens on the first drawn frame; a key before it is not an answer
  hold d
  wait_for 10 test ! -e "$recovery" && break
done
check "Discard deletes the recovery file" test ! -e "$recovery"
check "and leaves the scene file alone" cmp -s scene.json before_discard.json
kill -TERM "$viewer"; wait "$viewer" 2>/dev/null

start
hold t
check "an untitled scene autosaves under XDG_STATE_HOME" wait_for 30 test -s state/texview/untitled.recovery.json
check "SIGKILL ends the untitled viewer" killed
start
frames 2
hold r
check "and is restored from there" wait_for 30 said "restored the unsaved changes from $out/state/texview/untitled.recovery.json" stdout.txt
kill -TERM "$viewer"; wait "$viewer" 2>/dev/null

if [ $fails -ne 0 ]; then
  echo "$fails viewer recovery check(s) failed; viewer stdout and stderr:"; cat stdout.txt stderr.txt; exit 1
fi
echo "all viewer recovery checks passed"

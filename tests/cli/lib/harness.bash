# Shared by the command-line and window tests in tests/cli (sourced, not run by ctest).
fails=0

check() {  # check NAME CONDITION...: count a failure when the condition fails
  local name=$1; shift
  if "$@"; then echo "ok   $name"; else echo "FAIL $name"; fails=$((fails + 1)); fi
}

# expect_error NAME PATTERN ARGS...: `$bin ARGS` exits 2 with one stderr line matching PATTERN
# (the script's $bin and $out).
expect_error() {
  local name=$1 pattern=$2; shift 2
  "$bin" "$@" >"$out/stdout.txt" 2>"$out/stderr.txt"
  local rc=$?
  local lines; lines=$(wc -l <"$out/stderr.txt")
  if [ "$rc" -eq 2 ] && [ "$lines" -eq 1 ] && grep -Eq -- "$pattern" "$out/stderr.txt"; then
    echo "ok   $name"
  else
    echo "FAIL $name (exit $rc, $lines stderr lines): $(cat "$out/stderr.txt")"; fails=$((fails + 1))
  fi
}

# The window tests run the viewer with --stats stats.csv in the current folder: a row a frame.
# Inputs wait for drawn frames, not fixed times, so slow (sanitizer) builds see each of them.
rows() { [ "$(wc -l <stats.csv)" -ge "$1" ]; }
frames() { wait_for 120 rows $(($(wc -l <stats.csv) + $1)) || echo "FAIL: no new frames for 120 s" >&2; }
# ImGui 1.86 samples key state once a frame, so its own keys are held across two frames. A
# frame's stats row is written before it polls the events its successor reads, so 2 new rows
# mean a whole frame has seen the keys down. A combination is released last key first: released
# ctrl first, the X server's autorepeat could type a bare "a" between the two releases while a
# slow frame held ctrl+a (the select-all then took "a" as the field's text: "ab.json",
# "aquit.mp4" on a loaded machine, viewer_files and viewer_export failing). The window tests'
# own X servers also run without autorepeat (Xvfb -r), so a key held across slow frames is one
# press.
release() {
  local IFS=+ i
  local -a keys=($1)
  for ((i = ${#keys[@]} - 1; i >= 0; i--)); do xdotool keyup "${keys[i]}"; done
}
hold() { xdotool keydown "$1"; sleep 0.1; frames 2; release "$1"; frames 1; }


wait_for() {  # wait_for SECONDS COMMAND...: poll until the command succeeds
  local limit=$1; shift
  local i
  for ((i = 0; i < limit * 10; i++)); do "$@" && return 0; sleep 0.1; done
  return 1
}

require_tools() {  # require_tools TOOL...: fail clearly when test.sh's packages are missing
  local tool
  for tool in "$@"; do
    command -v "$tool" >/dev/null || { echo "FAIL: $tool is missing (./test.sh installs imagemagick, python3, xdotool)"; exit 1; }
  done
}

# start_viewer ARGS...: the viewer (the script's $bin) with --stats stats.csv, stdout.txt and
# stderr.txt in the current folder; sets $viewer and $wid, focuses the window with the cursor at
# its centre and waits for frames. Exits the script when no window appears.
start_viewer() {
  timeout 600 "$bin" "$@" --stats stats.csv >stdout.txt 2>stderr.txt &
  viewer=$!
  wid=$(timeout 30 xdotool search --sync --onlyvisible --name texview | head -1)
  check "the viewer window appears" test -n "$wid"
  if [ -z "$wid" ]; then kill "$viewer" 2>/dev/null; cat stderr.txt; exit 1; fi
  xdotool windowfocus --sync "$wid"
  eval "$(xdotool getwindowgeometry --shell "$wid")"
  xdotool mousemove --window "$wid" $((WIDTH / 2)) $((HEIGHT / 2))
  check "frames are being drawn" wait_for 30 rows 4
}

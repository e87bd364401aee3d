#!/usr/bin/env bash
# The viewer's frame (--frames N --screenshot PATH --hide-ui) equals `texview render` of the same
# scene, camera and size. Tolerance: at most 0.1% of the pixels may differ by more than 1% (fuzz).
# Also: without --hide-ui the screenshot shows the UI; --play flies a path on a fixed 1/30 s clock;
# a scene, path or stats file that cannot be used exits 2 with one line on stderr, before any window.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$(realpath "$1") src=$(realpath "$2") out=$(realpath -m "$3")/viewer_screenshot
if [ -z "${DISPLAY:-}" ]; then
  exec xvfb-run -a -s "-screen 0 1280x1024x24 -r" bash "$0" "$@"
fi
require_tools compare
mkdir -p "$out"
cd "$out" || exit 1
# differing PIXELS A B: pixels whose colours differ by more than 1% (ImageMagick AE metric)
# (a missing or unreadable image counts as all pixels differing)
differing() {
  local n
  n=$(compare -metric AE -fuzz 1% "$1" "$2" null: 2>&1)
  if [[ "$n" =~ ^[0-9]+$ ]]; then echo "$n"; else echo 999999999; fi
}
png_size() { od -An -tu1 -j16 -N8 "$1" | awk '{print $3*256+$4 "x" $7*256+$8}'; }
le() { [ "$1" -le "$2" ]; }
ge() { [ "$1" -ge "$2" ]; }

W=320 H=180 pixels=$((320 * 180)) allowed=$((320 * 180 / 1000))
for scene in default shapes grid50; do
  rm -f "viewer_$scene.png" "render_$scene.png"
  timeout 120 "$bin" "$src/assets/scenes/$scene.json" --width $W --height $H --frames 5 \
    --screenshot "viewer_$scene.png" --hide-ui >/dev/null
  check "$scene: viewer exits 0 after --frames 5" test $? -eq 0
  "$bin" render "$src/assets/scenes/$scene.json" -o "render_$scene.png" --width $W --height $H >/dev/null
  check "$scene: screenshot is ${W}x$H" test "$(png_size "viewer_$scene.png")" = "${W}x$H"
  n=$(differing "viewer_$scene.png" "render_$scene.png")
  echo "     $scene: $n of $pixels pixels differ (allowed $allowed)"
  check "$scene: viewer frame matches texview render" le "${n:-999999}" $allowed
done

# Without --hide-ui the screenshot is the window, panels included: much of it differs.
timeout 120 "$bin" "$src/assets/scenes/shapes.json" --width 960 --height 540 --frames 3 --screenshot ui.png >/dev/null
"$bin" render "$src/assets/scenes/shapes.json" -o render_960.png --width 960 --height 540 >/dev/null
n=$(differing ui.png render_960.png)
echo "     with UI: $n of $((960 * 540)) pixels differ"
check "screenshot without --hide-ui shows the UI" ge "${n:-0}" $((960 * 540 / 10))

# --play with --frames: frame i sits at t = i/30 s, so frame 30 is the path's end at t = 1 s.
cat >path.json <<'JSON'
{"keyframes": [
  {"time": 0, "position": [1.2, -7.2, 3.2], "target": [0, 0.4, -0.1], "fov_y_deg": 40},
  {"time": 1, "position": [-3, -5, 2], "target": [0, 0, 0], "fov_y_deg": 40}
]}
JSON
timeout 120 "$bin" "$src/assets/scenes/shapes.json" --width $W --height $H --frames 31 --play path.json \
  --stats play.csv --screenshot play_end.png --hide-ui >/dev/null
check "--play exits 0" test $? -eq 0
mid=$(awk -F, '$1 == 15 {printf "%.3f %.3f %.3f", $18, $19, $20}' play.csv)
check "--play: frame 15 (t=0.5 s) is half-way along the path ($mid)" test "$mid" = "-0.900 -6.100 2.600"
"$bin" render "$src/assets/scenes/shapes.json" -o play_render.png --width $W --height $H \
  --set 'camera.position=[-3,-5,2]' --set 'camera.target=[0,0,0]' >/dev/null
n=$(differing play_end.png play_render.png)
check "--play: last frame matches render at the path's end ($n pixels differ)" le "${n:-999999}" $allowed

# Files that cannot be used: exit 2, one line on stderr naming the problem.
expect_error() {  # expect_error NAME PATTERN ARGS...
  local name=$1 pattern=$2; shift 2
  timeout 60 "$bin" "$@" >stdout.txt 2>stderr.txt
  local rc=$? lines
  lines=$(wc -l <stderr.txt)
  if [ "$rc" -eq 2 ] && [ "$lines" -eq 1 ] && grep -Eq -- "$pattern" stderr.txt; then
    echo "ok   $name"
  else
    echo "FAIL $name (exit $rc, $lines stderr lines): $(cat stderr.txt)"; fails=$((fails + 1))
  fi
}
printf '{"objects": [{"shape": "cube", "material": {"kd": 1.7}}]}' >bad_scene.json
expect_error "bad scene exits 2 naming the field" 'bad_scene.json: objects\[0\]\.material\.kd' bad_scene.json --frames 1
expect_error "missing scene exits 2" 'no_such_scene.json' no_such_scene.json --frames 1
printf '{"keyframes": [{"time": 0, "position": [0,0,0], "target": [0,0,0]}]}' >bad_path.json
expect_error "bad camera path exits 2 naming the field" 'bad_path.json: keyframes\[0\]\.target' \
  "$src/assets/scenes/shapes.json" --play bad_path.json --frames 1
expect_error "unwritable stats file exits 2" 'no_such_dir/s.csv' "$src/assets/scenes/shapes.json" \
  --stats no_such_dir/s.csv --frames 1

# Issue 21, F7: a texture that fails to load is named with the scene file; under --frames the
# run is a script and fails as `render` fails: exit 2, the message, and no screenshot.
printf '{"camera": {"position": [1.2,-7.2,3.2], "target": [0,0.4,-0.1]}, "objects": [{"shape": "cube", "texture": {"image": "missing.png"}}]}' >missing_tex.json
echo precious >kept.png
timeout 120 "$bin" missing_tex.json --width 64 --height 36 --frames 2 --hide-ui --screenshot kept.png >/dev/null 2>stderr.txt
check "F7 a missing texture under --frames exits 2" test $? -eq 2
check "F7 the message names the scene file and the field" \
  grep -q '^texview: missing_tex.json: objects\[0\]\.texture\.image: texture missing.png: not found' stderr.txt
check "F7 and the screenshot is not written over the old file" test "$(cat kept.png)" = precious
# Issue 21, F3: an up whose float length under- or overflows draws the scene, not an empty frame.
printf '{"render": {"width": 64, "height": 36}, "objects": []}' >up_empty.json
timeout 120 "$bin" up_empty.json --frames 2 --hide-ui --screenshot up_empty.png >/dev/null 2>&1
for up in '[1e-30,0,1e-30]' '[3e38,3e38,3e38]'; do
  printf '{"camera": {"up": %s}, "render": {"width": 64, "height": 36}, "objects": [{"shape": "cube", "scale": [8,8,8]}]}' "$up" >up.json
  rm -f up.png
  timeout 120 "$bin" up.json --frames 2 --hide-ui --screenshot up.png >/dev/null 2>&1
  rc=$? n=$(differing up.png up_empty.png)
  check "F3 camera.up $up in the viewer: exit 0 and a frame that is not empty ($n pixels drawn)" test $rc -eq 0 -a "$n" -gt 100 -a "$n" -lt 999999999
done

if [ $fails -ne 0 ]; then echo "$fails viewer screenshot check(s) failed"; exit 1; fi
echo "all viewer screenshot checks passed"

#!/usr/bin/env bash
# The viewer's reference view (F5, F7) and split view (F6, [ ]), by real key presses (xdotool):
#   F5        the reference is cast in the background while frames keep coming; when done, the
#             log gives its ms and PSNR, then the ground truth is refined (1, 4, 16, 64, 256 rays a
#             pixel) and the log gives its figures; the frame is a heat map (mostly dark: the
#             engine is close to the truth)
#   F7        the finished ground truth itself: equal to `texview render --reference --samples 16`
#   F5; F6    split: left of the wiper the scene's settings (equal to `texview render`), right of
#             it the second set (Gouraud here, equal to `render --set render.shading=gouraud`),
#             and a white wiper column between
#   ]         the wiper moves right by 5% of the width
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$(realpath "$1") src=$(realpath "$2") out=$(realpath -m "$3")/viewer_compare
if [ -z "${TEXVIEW_PRIVATE_X:-}" ]; then
  TEXVIEW_PRIVATE_X=1 exec xvfb-run -a -s "-screen 0 1280x1024x24 -r" bash "$0" "$@"
fi
require_tools xdotool compare convert
rm -rf "$out"; mkdir -p "$out"; cd "$out" || exit 1
rows() { [ "$(wc -l <stats.csv)" -ge "$1" ]; }
said() { [ "$(grep -c "$1" stdout.txt)" -ge "$2" ]; }
frames() { wait_for 120 rows $(($(wc -l <stats.csv) + $1)) || echo "FAIL: no new frames for 120 s" >&2; }
press() { xdotool key "$@"; frames 2; }
shot() {  # shot NAME: F12, then move the newest screenshot to NAME.png
  local n; n=$(grep -c 'screenshot saved to' stdout.txt)
  xdotool key F12
  wait_for 60 said 'screenshot saved to' $((n + 1))
  mv "$(ls -t texview-*.png | head -1)" "$1.png"
}
differing() {  # differing A B [GEOMETRY]: pixels further apart than 2%
  local n
  n=$(compare -metric AE -fuzz 2% ${3:+-extract $3} "$1" ${3:+-extract $3} "$2" null: 2>&1)
  [[ "$n" =~ ^[0-9]+$ ]] && echo "$n" || echo 999999999
}
W=320 H=180
cat >scene.json <<'JSON'
{
  "camera": {"position": [0, -6, 2.5], "target": [0, 0, 0.3], "fov_y_deg": 50},
  "light": {"position": [4, -6, 8]},
  "render": {"width": 320, "height": 180, "background": [0.3, 0.35, 0.4]},
  "objects": [
    {"shape": "plane", "segments": "auto", "position": [0, 0, -1], "scale": [8, 8, 1], "material": {"color": [1, 1, 1]},
     "texture": {"type": "image", "image": "checker.png", "scale": [4, 4]}},
    {"shape": "sphere", "segments": "auto", "position": [0, 0, 0.3], "material": {"color": [1, 1, 1]},
     "texture": {"type": "image", "image": "uvgrid.png"}}
  ]
}
JSON
"$bin" render scene.json --reference --samples 16 -o expected_truth.png >/dev/null
"$bin" render scene.json -o expected_left.png >/dev/null
"$bin" render scene.json --set render.shading=gouraud -o expected_right.png >/dev/null

timeout 600 "$bin" scene.json --width $W --height $H --stats stats.csv >stdout.txt 2>stderr.txt &
viewer=$!
wid=$(timeout 30 xdotool search --sync --onlyvisible --name texview | head -1)
check "the viewer window appears" test -n "$wid"
if [ -z "$wid" ]; then kill "$viewer" 2>/dev/null; cat stderr.txt; exit 1; fi
xdotool windowfocus --sync "$wid"
check "frames are being drawn" wait_for 30 rows 4
press Tab  # no UI over the frame

press F5
check "F5 turns the reference view on" wait_for 30 said 'reference view on' 1
check "the cast finishes and the log gives ms and PSNR" wait_for 120 said 'reference view: cast in .* ms, PSNR' 1
check "frames kept coming while it cast" test "$(wc -l <stats.csv)" -ge 8
check "the truth converges to 256 rays a pixel, and the log gives what the user sees" \
  wait_for 400 said 'ground truth: 256 rays a pixel in .* ms; what the user sees: PSNR' 1
frames 2
shot heat
# Against the converged truth (about 11; against the 1-ray level the jitter's noise brings it to
# about 20, so the shot waits for convergence rather than catch whichever level is up).
mean=$(convert heat.png -colorspace gray -format '%[fx:mean*255]' info:)
check "the heat map is mostly dark (mean grey $mean < 20)" awk -v m="$mean" 'BEGIN { exit !(m < 20) }'
press F7
shot truth
n=$(differing truth.png expected_truth.png)
check "F7 shows the ground truth, equal to render --reference --samples 16 ($n pixels differ)" test "$n" -le 2

press F7
press F5
press F6
check "F6 turns the split view on" wait_for 30 said 'split view on' 1
shot split
half=$((W / 2))
n=$(differing split.png expected_left.png $((half - 1))x${H}+0+0)
check "left of the wiper: the scene's settings ($n pixels differ)" test "$n" -le 2
n=$(differing split.png expected_right.png $((W - half - 1))x${H}+$((half + 1))+0)
check "right of the wiper: the second set, Gouraud ($n pixels differ)" test "$n" -le 2
wiper=$(convert split.png -crop 1x${H}+${half}+0 -colorspace gray -format '%[fx:minima*255]' info:)
check "a white wiper between them" awk -v m="$wiper" 'BEGIN { exit !(m > 250) }'
n=$(differing expected_left.png expected_right.png $((W - half - 1))x${H}+$((half + 1))+0)
check "(and there Phong and Gouraud differ: $n pixels, so the check can fail)" test "$n" -ge 20
press bracketright
shot moved
n=$(differing moved.png expected_left.png 10x${H}+$((half + 4))+0)
check "] moves the wiper right: left settings now reach past the middle ($n pixels differ)" test "$n" -le 2

xdotool key ctrl+q
wait_for 30 bash -c "! kill -0 $viewer 2>/dev/null"
check "the viewer exits" bash -c "! kill -0 $viewer 2>/dev/null"
kill "$viewer" 2>/dev/null
echo "$fails failed"
[ "$fails" -eq 0 ]

#!/usr/bin/env bash
# The ends of the command line's numeric ranges: the value just past each end is refused with one
# line and exit 2 before anything is rendered, and the end itself is taken (docs/export.md).
# Beside export_cli.sh, which covers the exports themselves; issue 30's mutation run found
# `--fps` checked only at 0.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$1 src=$2 out=$3/limits
rm -rf "$out" && mkdir -p "$out"
scene=$src/assets/scenes/default.json
printf '{"keyframes": [{"time": 0, "position": [0,-30,12], "target": [0,0,0]}]}' >"$out/still.json"
size=(--width 32 --height 18)

expect_error "--fps just over 1000" 'frames a second \(--fps\) must be in \[0\.001, 1000\], got 1000\.5' \
  render "$scene" --path "$out/still.json" --fps 1000.5 -o "$out/over/%d.png" "${size[@]}"
check "nothing written for it" test ! -e "$out/over"
"$bin" render "$scene" --path "$out/still.json" --fps 1000 -o "$out/top/%d.png" "${size[@]}" >/dev/null 2>&1
check "--fps 1000 is taken: one frame of the one-keyframe path" test "$(ls "$out/top" 2>/dev/null | wc -l)" -eq 1

# SPEC §9's shadow map: one past the 4096 cap is refused with the memory named (the map is
# bounded: six 4096-square float faces, 384 MiB).
expect_error "a shadow map past 4096 texels a side" \
  'default\.json: render\.shadow\.resolution: must be an integer in \[16,4096\] texels a cube face side \(4096 already holds 384 MiB\), got 4097' \
  render "$scene" -o "$out/shadow_over.png" "${size[@]}" --set render.shadow.resolution=4097
check "nothing written for it" test ! -e "$out/shadow_over.png"
expect_error "an even shadow kernel" 'render\.shadow\.kernel: must be an odd integer in \[1,15\], got 4' \
  render "$scene" -o "$out/shadow_even.png" "${size[@]}" --set render.shadow.kernel=4
# (4096 itself is taken: tests/scene_test.cpp; drawing it here would cost 8 s of page faults.)

echo "$fails failed"
[ "$fails" -eq 0 ]
